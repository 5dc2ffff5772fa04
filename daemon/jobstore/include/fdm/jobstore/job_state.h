// The states of a job and the one table of legal transitions between them. Every state change
// the job store makes is checked against this table; docs/ARCHITECTURE.md ("The job store")
// draws it.
//
//   queued -> slicing -> ready -> printing -> done
//                                 printing <-> paused
//   printing, paused -> interrupted -> printing (resumed from the checkpoint)
//   any unfinished state -> cancelled; slicing, printing, paused, interrupted -> failed
//   slicing -> queued (restarted), ready -> queued (sliced again), failed -> queued (retried)
//
// Thread-safety: constants and pure functions.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string_view>

namespace fdm::jobstore {

enum class JobState : uint8_t {
  kQueued,       // waiting to be sliced
  kSlicing,      // a worker is slicing and planning it
  kReady,        // its program is made; waiting for its machine, its start time and the plate
  kPrinting,     // streaming to the machine
  kPaused,       // stopped at a safe point; the machine holds the build
  kDone,         // built (final)
  kFailed,       // stopped by an error; may be queued again
  kCancelled,    // stopped by an operator (final)
  kInterrupted,  // the build stopped without the daemon's say (a crash, power, a lost link)
};

inline constexpr JobState kAllJobStates[] = {
    JobState::kQueued,   JobState::kSlicing,   JobState::kReady,
    JobState::kPrinting, JobState::kPaused,    JobState::kDone,
    JobState::kFailed,   JobState::kCancelled, JobState::kInterrupted};

// "queued", "slicing", ...: the names in the database, the API and messages.
std::string_view JobStateName(JobState state);
std::optional<JobState> ParseJobState(std::string_view name);

// A legal transition and what it means (the reason recorded when none is given).
struct JobTransition {
  JobState from;
  JobState to;
  std::string_view meaning;
};

// The table, in the order of the diagram above.
std::span<const JobTransition> LegalTransitions();
bool IsLegalTransition(JobState from, JobState to);
// True for states no transition leaves (done, cancelled).
bool IsFinal(JobState state);

}  // namespace fdm::jobstore
