#include "job_json.h"

#include "fdm/routes/iso_time.h"

namespace fdm::routes::internal {
namespace {

// Sets `key` (ISO 8601 UTC) and `key`_unix_ms, both null when there is no time.
void PutTime(json& out, const std::string& key, std::optional<int64_t> unix_ms) {
  if (unix_ms) {
    out[key] = FormatIsoTimeUtc(*unix_ms);
    out[key + "_unix_ms"] = *unix_ms;
  } else {
    out[key] = nullptr;
    out[key + "_unix_ms"] = nullptr;
  }
}

json CheckpointJson(const jobstore::Checkpoint& c) {
  json out = {{"command_index", c.command_index}, {"z_step", c.z_step}};
  PutTime(out, "at", c.at_unix_ms);
  return out;
}

}  // namespace

json JobJson(const jobstore::JobRecord& job) {
  json out = {{"id", job.id},
              {"name", job.name},
              {"state", jobstore::JobStateName(job.state)},
              {"machine", job.machine},
              {"method", job.method},
              {"profile", job.profile},
              {"priority", job.priority},
              {"part_count", job.part_count}};
  PutTime(out, "not_before", job.not_before_unix_ms);
  PutTime(out, "created", job.created_unix_ms);
  PutTime(out, "updated", job.updated_unix_ms);
  out["checkpoint"] = job.checkpoint ? CheckpointJson(*job.checkpoint) : json(nullptr);
  return out;
}

json JobDetailJson(const jobstore::JobDetail& detail, const std::optional<JobProgress>& progress) {
  json out = JobJson(detail.job);
  json parts = json::array();
  for (const jobstore::JobPart& p : detail.parts) {
    parts.push_back({{"name", p.name},
                     {"hash", p.hash},
                     {"bytes", p.bytes},
                     {"corner_mm", p.corner_mm ? json(*p.corner_mm) : json(nullptr)}});
  }
  out["parts"] = std::move(parts);
  json events = json::array();
  for (const jobstore::JobEvent& e : detail.events) {
    json event = {{"id", e.id},
                  {"from", e.from ? json(jobstore::JobStateName(*e.from)) : json(nullptr)},
                  {"to", jobstore::JobStateName(e.to)},
                  {"reason", e.reason},
                  {"actor", e.actor}};
    PutTime(event, "at", e.at_unix_ms);
    events.push_back(std::move(event));
  }
  out["events"] = std::move(events);
  json steps = json::array();
  for (const jobstore::Checkpoint& c : detail.steps) steps.push_back(CheckpointJson(c));
  out["steps"] = std::move(steps);
  out["progress"] = progress ? ProgressJson(*progress) : json(nullptr);
  return out;
}

json ProgressJson(const JobProgress& p) {
  json out = {{"machine", p.machine},
              {"commands_executed", p.commands_executed},
              {"commands_total", p.commands_total},
              {"z_step", p.z_step},
              {"z_steps", p.z_steps},
              {"elapsed_s", p.elapsed_s},
              {"remaining_s", p.remaining_s}};
  PutTime(out, "finish_by", p.finish_by_unix_ms);
  return out;
}

json EstimateJson(const jobstore::JobRecord& job, std::optional<double> build_s,
                  const std::optional<JobProgress>& progress, int64_t now_unix_ms) {
  if (!build_s) return nullptr;
  json out = {{"build_s", *build_s}};
  std::optional<int64_t> finish;
  if (progress) {
    finish = progress->finish_by_unix_ms;
  } else if (job.state == jobstore::JobState::kReady) {
    const int64_t start = std::max(now_unix_ms, job.not_before_unix_ms.value_or(now_unix_ms));
    finish = start + static_cast<int64_t>(*build_s * 1000.0);
  }
  PutTime(out, "finish_by", finish);
  return out;
}

json MachineJson(const daemon::MachineConfig& machine, const MachineState* state,
                 bool plate_clear) {
  json out = {{"name", machine.name},
              {"device", machine.device},
              {"baud", machine.baud},
              {"profile", machine.profile},
              {"envelope_mm", machine.envelope_mm},
              {"plate_clear", plate_clear}};
  if (state == nullptr) {
    out["link"] = "unknown";
    out["activity"] = "unknown";
    out["tty"] = "";
    out["job"] = nullptr;
    out["last_error"] = "";
    out["link_stats"] = json::object();
    out["exec_next"] = nullptr;
    out["plate_sensor"] = "unknown";
    out["calibration"] = nullptr;
    return out;
  }
  out["link"] = state->link;
  out["activity"] = state->activity;
  out["tty"] = state->device;
  out["job"] = state->job ? json(*state->job) : json(nullptr);
  out["last_error"] = state->last_error;
  json stats = json::object();
  for (const auto& [name, value] : state->link_stats) stats[name] = value;
  out["link_stats"] = std::move(stats);
  out["exec_next"] = state->exec_next;
  out["plate_sensor"] = state->plate_sensor;
  if (const std::optional<CalibrationRecording>& r = state->calibration) {
    json rec = {{"run", r->run},         {"end_index", r->end_index},
                {"state", r->state},     {"measurements", r->measurements},
                {"skipped", r->skipped}, {"message", r->message}};
    rec["first_id"] = r->measurements ? json(r->first_id) : json(nullptr);
    rec["last_id"] = r->measurements ? json(r->last_id) : json(nullptr);
    out["calibration"] = std::move(rec);
  } else {
    out["calibration"] = nullptr;
  }
  return out;
}

}  // namespace fdm::routes::internal
