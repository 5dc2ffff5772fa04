// Response: what a route handler returns: a status and a JSON body, extra headers, or an event
// stream. Every error the API gives has one shape,
//   {"error": {"code": "not_found", "message": "no route for GET /v1/nope"}}
// with a stable snake_case code for programs and a message for people (docs/API.md lists the
// codes).
//
// Thread-safety: a value type.
#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "fdm/common/status.h"

namespace fdm::api {

class EventTopic;

struct Response {
  int status = 200;
  // Sent as application/json, unless it is null and the status is 204 (no body).
  nlohmann::json body;
  std::vector<std::pair<std::string, std::string>> headers;  // e.g. {"Allow", "GET, POST"}
  // When set, the response is a text/event-stream of this topic's events, from the moment the
  // handler returns until the client leaves or the server stops; status and body are not used.
  std::shared_ptr<EventTopic> events;

  // A JSON body with `status`.
  static Response Json(nlohmann::json body, int status = 200);
  // The error shape with `status`, `code` and `message`.
  static Response Error(int status, std::string_view code, std::string_view message);
  // A failed Status as an error: InvalidArgument, DataError and OutOfRange 400 "bad_request",
  // NotFound 404 "not_found", FailedPrecondition 409 "conflict", Unavailable 503 "unavailable",
  // Cancelled 503 "cancelled", IoError and Internal 500 "internal". REQUIRES: !status.ok().
  static Response FromStatus(const Status& status);
  // The event stream of `topic`. REQUIRES: topic != nullptr.
  static Response EventStream(std::shared_ptr<EventTopic> topic);
};

}  // namespace fdm::api
