// The events fdmd publishes on its event stream (GET /v1/events), as type and JSON data, so the
// routes and the daemon's runners publish one shape (docs/API.md lists them):
//
//   event: job      data: {"job": 12, "state": "printing", "reason": "...", "actor": "api"}
//   event: machine  data: {"machine": "p400", "plate_clear": true, "actor": "api"}
//
// A deleted job is a "job" event with the state "deleted".
//
// Thread-safety: pure functions.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace fdm::routes {

inline constexpr std::string_view kJobEventType = "job";
inline constexpr std::string_view kMachineEventType = "machine";
inline constexpr std::string_view kDeletedState = "deleted";

// The data of a "job" event: the job entered `state` (a job state's name, or kDeletedState).
std::string JobEventData(int64_t job, std::string_view state, std::string_view reason,
                         std::string_view actor);

// The data of a "machine" event about its plate.
std::string PlateEventData(std::string_view machine, bool plate_clear, std::string_view actor);

}  // namespace fdm::routes
