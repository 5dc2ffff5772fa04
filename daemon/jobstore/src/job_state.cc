#include "fdm/jobstore/job_state.h"

#include <algorithm>

namespace fdm::jobstore {
namespace {

using S = JobState;

constexpr JobTransition kTransitions[] = {
    {S::kQueued, S::kSlicing, "slicing started"},
    {S::kSlicing, S::kReady, "sliced and planned"},
    {S::kReady, S::kPrinting, "started on the machine"},
    {S::kPrinting, S::kDone, "built"},
    {S::kPrinting, S::kPaused, "paused at a safe point"},
    {S::kPaused, S::kPrinting, "resumed"},
    {S::kPrinting, S::kInterrupted, "the build stopped unexpectedly"},
    {S::kPaused, S::kInterrupted, "the paused build was lost"},
    {S::kInterrupted, S::kPrinting, "resumed from the checkpoint"},
    {S::kQueued, S::kCancelled, "cancelled"},
    {S::kSlicing, S::kCancelled, "cancelled"},
    {S::kReady, S::kCancelled, "cancelled"},
    {S::kPrinting, S::kCancelled, "cancelled"},
    {S::kPaused, S::kCancelled, "cancelled"},
    {S::kInterrupted, S::kCancelled, "cancelled"},
    {S::kFailed, S::kCancelled, "cancelled"},
    {S::kSlicing, S::kFailed, "slicing failed"},
    {S::kPrinting, S::kFailed, "the build failed"},
    {S::kPaused, S::kFailed, "the build failed"},
    {S::kInterrupted, S::kFailed, "given up"},
    {S::kSlicing, S::kQueued, "slicing restarts"},
    {S::kReady, S::kQueued, "to be sliced again"},
    {S::kFailed, S::kQueued, "retried"},
};

constexpr std::string_view kNames[] = {"queued", "slicing", "ready",     "printing",   "paused",
                                       "done",   "failed",  "cancelled", "interrupted"};

}  // namespace

std::string_view JobStateName(JobState state) { return kNames[static_cast<size_t>(state)]; }

std::optional<JobState> ParseJobState(std::string_view name) {
  for (JobState s : kAllJobStates) {
    if (JobStateName(s) == name) return s;
  }
  return std::nullopt;
}

std::span<const JobTransition> LegalTransitions() { return kTransitions; }

bool IsLegalTransition(JobState from, JobState to) {
  return std::any_of(std::begin(kTransitions), std::end(kTransitions),
                     [&](const JobTransition& t) { return t.from == from && t.to == to; });
}

bool IsFinal(JobState state) {
  return std::none_of(std::begin(kTransitions), std::end(kTransitions),
                      [&](const JobTransition& t) { return t.from == state; });
}

}  // namespace fdm::jobstore
