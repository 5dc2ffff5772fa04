// What the job store keeps of a job, as value types: a new job as submitted, a job as stored,
// its parts, its events and its checkpoint. Times are milliseconds since the Unix epoch (UTC).
//
// Thread-safety: value types.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "fdm/jobstore/job_state.h"

namespace fdm::jobstore {

using JobId = int64_t;

// Limits on what a job holds; a submission beyond one is refused with the limit in the message.
inline constexpr size_t kMaxPartsPerJob = 64;
inline constexpr size_t kMaxNameBytes = 255;     // job and part names
inline constexpr size_t kMaxReasonBytes = 1000;  // an event's reason
inline constexpr int kMinPriority = -1000;
inline constexpr int kMaxPriority = 1000;

// A part of a job: a stored part (part_store.h) under the name it was submitted with. The name is
// only a label: the file in the state directory is named by the part's hash.
struct JobPart {
  std::string name;
  std::string hash;  // 16 lowercase hex digits (FNV-1a, 64 bits, of the bytes)
  uint64_t bytes = 0;
  std::optional<std::array<double, 3>> corner_mm;  // where its lowest corner goes; none: in a row
};

struct NewJob {
  std::string name;
  std::vector<JobPart> parts;    // bytes is filled in by the store
  std::string method = "local";  // local, conventional or uniform
  std::string profile;           // the calibration profile
  std::string machine;           // the machine's name in the configuration
  int priority = 0;              // higher runs first
  std::optional<int64_t> not_before_unix_ms;
};

// The last command the machine reported executed, and the z step it belongs to.
struct Checkpoint {
  uint64_t command_index = 0;
  uint32_t z_step = 0;
  int64_t at_unix_ms = 0;
};

struct JobRecord {
  JobId id = 0;
  std::string name;
  JobState state = JobState::kQueued;
  std::string method;
  std::string profile;
  std::string machine;
  int priority = 0;
  std::optional<int64_t> not_before_unix_ms;
  int64_t created_unix_ms = 0;
  int64_t updated_unix_ms = 0;
  size_t part_count = 0;
  std::optional<Checkpoint> checkpoint;
};

// One state change. The submission is the first event, from no state to queued.
struct JobEvent {
  int64_t id = 0;
  int64_t at_unix_ms = 0;
  std::optional<JobState> from;
  JobState to = JobState::kQueued;
  std::string reason;
  std::string actor;
};

// A job with everything the store holds about it.
struct JobDetail {
  JobRecord job;
  std::vector<JobPart> parts;    // in submission order
  std::vector<JobEvent> events;  // oldest first
  // The last command index reported in each z step, by z step.
  std::vector<Checkpoint> steps;
};

}  // namespace fdm::jobstore
