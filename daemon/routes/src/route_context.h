// What every handler of fdm_routes shares: the context AddRoutes was given, the clock, the
// error codes of docs/API.md's Endpoints section, and the wrapper that turns a handler's failed
// Status into the API's error shape. Handlers return Result<Response>: a Status for the common
// codes (Response::FromStatus), a Response made with Response::Error for an endpoint's own codes.
//
// Thread-safety: a Context is shared by the handlers, which run on one thread (routes.h).
#pragma once

#include <functional>
#include <memory>
#include <string_view>

#include "fdm/api/request.h"
#include "fdm/api/response.h"
#include "fdm/api/router.h"
#include "fdm/routes/routes.h"

namespace fdm::routes::internal {

// The codes the endpoints add to the transport's (docs/API.md).
inline constexpr std::string_view kBadStl = "bad_stl";
inline constexpr std::string_view kPayloadTooLarge = "payload_too_large";
inline constexpr std::string_view kUnsupportedMediaType = "unsupported_media_type";
inline constexpr std::string_view kUnknownMachine = "unknown_machine";
inline constexpr std::string_view kUnknownPart = "unknown_part";
inline constexpr std::string_view kUnreadablePart = "unreadable_part";

struct Context {
  RoutesContext routes;
  int64_t started_unix_ms = 0;

  int64_t Now() const;
  jobstore::JobStore& store() const { return *routes.store; }
  DaemonControl& control() const { return *routes.control; }
  const daemon::Config& config() const { return *routes.config; }
  void Publish(std::string_view type, std::string data) const;
};

using Reply = Result<api::Response>;
using ContextHandler = std::function<Reply(const Context&, const api::Request&)>;

// Registers `handler` for `method` and `pattern`, with `context` bound and failures answered in
// the error shape.
Status Add(api::Router& router, std::string_view method, std::string_view pattern,
           std::shared_ptr<const Context> context, ContextHandler handler);

// The job endpoints (job_routes.cc), parts (part_routes.cc), machines (machine_routes.cc).
Status AddJobRoutes(api::Router& router, const std::shared_ptr<const Context>& context);
Status AddPartRoutes(api::Router& router, const std::shared_ptr<const Context>& context);
Status AddMachineRoutes(api::Router& router, const std::shared_ptr<const Context>& context);
// The calibration database's profiles and runs, read-only (calibration_routes.cc).
Status AddCalibrationRoutes(api::Router& router, const std::shared_ptr<const Context>& context);

}  // namespace fdm::routes::internal
