#include "fdm/api/response.h"

#include <cassert>

namespace fdm::api {

Response Response::Json(nlohmann::json body, int status) {
  Response r;
  r.status = status;
  r.body = std::move(body);
  return r;
}

Response Response::Error(int status, std::string_view code, std::string_view message) {
  return Json({{"error", {{"code", code}, {"message", message}}}}, status);
}

Response Response::FromStatus(const Status& status) {
  assert(!status.ok());
  switch (status.code()) {
    case StatusCode::kInvalidArgument:
    case StatusCode::kDataError:
    case StatusCode::kOutOfRange:
      return Error(400, "bad_request", status.message());
    case StatusCode::kNotFound:
      return Error(404, "not_found", status.message());
    case StatusCode::kFailedPrecondition:
      return Error(409, "conflict", status.message());
    case StatusCode::kUnavailable:
      return Error(503, "unavailable", status.message());
    case StatusCode::kCancelled:
      return Error(503, "cancelled", status.message());
    case StatusCode::kOk:
    case StatusCode::kIoError:
    case StatusCode::kInternal:
      break;
  }
  return Error(500, "internal", status.message());
}

Response Response::EventStream(std::shared_ptr<EventTopic> topic) {
  assert(topic != nullptr);
  Response r;
  r.events = std::move(topic);
  return r;
}

}  // namespace fdm::api
