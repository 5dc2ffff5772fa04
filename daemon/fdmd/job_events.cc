#include "job_events.h"

#include "fdm/routes/event_data.h"

namespace fdm::fdmd {

Status JobEvents::Transition(jobstore::JobStore& store, jobstore::JobId id, jobstore::JobState to,
                             std::string_view reason, std::string_view actor) {
  FDM_RETURN_IF_ERROR(store.Transition(id, to, reason, actor));
  if (topic_) {
    topic_->Publish(routes::kJobEventType,
                    routes::JobEventData(id, jobstore::JobStateName(to), reason, actor));
  }
  return Status::Ok();
}

void JobEvents::Progress(const routes::JobProgress& p) {
  Publish("progress", {{"job", p.job},
                       {"machine", p.machine},
                       {"commands_executed", p.commands_executed},
                       {"commands_total", p.commands_total},
                       {"z_step", p.z_step},
                       {"z_steps", p.z_steps},
                       {"elapsed_s", p.elapsed_s},
                       {"remaining_s", p.remaining_s},
                       {"finish_by_unix_ms", p.finish_by_unix_ms}});
}

void JobEvents::Slicing(jobstore::JobId id, std::string_view stage, double fraction) {
  Publish("slicing", {{"job", id}, {"stage", std::string(stage)}, {"fraction", fraction}});
}

void JobEvents::Machine(std::string_view machine, std::string_view link, std::string_view message) {
  Publish("machine", {{"machine", std::string(machine)},
                      {"link", std::string(link)},
                      {"message", std::string(message)}});
}

void JobEvents::Plate(std::string_view machine, bool clear, std::string_view actor) {
  if (topic_) {
    topic_->Publish(routes::kMachineEventType, routes::PlateEventData(machine, clear, actor));
  }
}

void JobEvents::Publish(std::string_view type, const nlohmann::json& data) {
  if (topic_)
    topic_->Publish(type, data.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
}

}  // namespace fdm::fdmd
