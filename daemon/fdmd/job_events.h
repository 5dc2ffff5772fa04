// JobEvents: the daemon's changes to jobs, made in the job store and then published on the API's
// event topic, so a client following /v1/events sees every state change fdmd makes, in order,
// and the progress of slicing and building (at most a few events a second per job).
//
// Event types and their data (JSON): "job" {"job", "state", "reason", "actor"} (the routes'
// shape, fdm/routes/event_data.h); "progress"
// {"job", "machine", "commands_executed", "commands_total", "z_step", "z_steps", "elapsed_s",
// "remaining_s", "finish_by_unix_ms"}; "slicing" {"job", "stage", "fraction"}; "machine"
// {"machine", "link", "message"}, or {"machine", "plate_clear", "actor"} for a plate confirmed
// clear or built on.
//
// Thread-safety: every member may be called from any thread; the store passed in is the
// caller's (one connection per thread).
#pragma once

#include <memory>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "fdm/api/event_topic.h"
#include "fdm/jobstore/job_store.h"
#include "fdm/routes/daemon_control.h"

namespace fdm::fdmd {

inline constexpr char kDaemonActor[] = "fdmd";

class JobEvents {
 public:
  explicit JobEvents(std::shared_ptr<api::EventTopic> topic) : topic_(std::move(topic)) {}

  // Moves the job in `store` and publishes the change when the store made it.
  Status Transition(jobstore::JobStore& store, jobstore::JobId id, jobstore::JobState to,
                    std::string_view reason, std::string_view actor = kDaemonActor);
  void Progress(const routes::JobProgress& progress);
  void Slicing(jobstore::JobId id, std::string_view stage, double fraction);
  void Machine(std::string_view machine, std::string_view link, std::string_view message);
  // The plate of `machine` was confirmed clear, or built on (the routes' plate event shape).
  void Plate(std::string_view machine, bool clear, std::string_view actor);

  const std::shared_ptr<api::EventTopic>& topic() const { return topic_; }

 private:
  void Publish(std::string_view type, const nlohmann::json& data);
  std::shared_ptr<api::EventTopic> topic_;
};

}  // namespace fdm::fdmd
