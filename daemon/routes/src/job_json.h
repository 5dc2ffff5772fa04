// The JSON the endpoints answer with (docs/API.md "Endpoints" shows each): a job as listed, a
// job's detail, its progress, a machine. Every time is given twice, as ISO 8601 UTC text ("at")
// and as milliseconds since the Unix epoch ("at_unix_ms"); lengths carry their unit in the key.
//
// Thread-safety: pure functions.
#pragma once

#include <optional>

#include <nlohmann/json.hpp>

#include "fdm/daemon/config.h"
#include "fdm/jobstore/job_record.h"
#include "fdm/routes/daemon_control.h"

namespace fdm::routes::internal {

using nlohmann::json;

// {"id", "name", "state", "machine", "method", "profile", "priority", "not_before",
//  "not_before_unix_ms", "created", "created_unix_ms", "updated", "updated_unix_ms",
//  "part_count", "checkpoint"}
json JobJson(const jobstore::JobRecord& job);
// JobJson with "parts", "events", "steps" and "progress" (null when it is not on a machine).
json JobDetailJson(const jobstore::JobDetail& detail, const std::optional<JobProgress>& progress);
json ProgressJson(const JobProgress& progress);
// {"build_s", "finish_by", "finish_by_unix_ms"}: the program's build-time estimate and when the
// job would be done: for a printing job from its progress, for a ready one from its start time
// (not before `now`); finish_by is null for the other states. Null without an estimate.
json EstimateJson(const jobstore::JobRecord& job, std::optional<double> build_s,
                  const std::optional<JobProgress>& progress, int64_t now_unix_ms);
// The configured machine, what its runner says of it (null: the runner has not reported it),
// and the store's plate state.
json MachineJson(const daemon::MachineConfig& machine, const MachineState* state, bool plate_clear);

}  // namespace fdm::routes::internal
