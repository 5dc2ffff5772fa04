#include "fdm/routes/routes.h"

#include <chrono>

#include "fdm/api/event_topic.h"
#include "fdm/routes/iso_time.h"
#include "json_input.h"
#include "program_uploads.h"
#include "route_context.h"

namespace fdm::routes {
namespace internal {

int64_t Context::Now() const {
  if (routes.clock) return routes.clock();
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

void Context::Publish(std::string_view type, std::string data) const {
  routes.events->Publish(type, std::move(data));
}

Status Add(api::Router& router, std::string_view method, std::string_view pattern,
           std::shared_ptr<const Context> context, ContextHandler handler) {
  return router.Add(
      method, pattern,
      [context = std::move(context), handler = std::move(handler)](const api::Request& request) {
        Reply reply = handler(*context, request);
        if (!reply) return api::Response::FromStatus(reply.error());
        return std::move(*reply);
      });
}

namespace {

Reply GetStatus(const Context& c, const api::Request& request) {
  FDM_RETURN_IF_ERROR(CheckQuery(request, {}));
  FDM_ASSIGN_OR_RETURN(const auto counts, c.store().CountByState());
  json jobs = json::object();
  int64_t total = 0;
  for (const auto& [state, n] : counts) {
    jobs[std::string(jobstore::JobStateName(state))] = n;
    total += n;
  }
  const int64_t now = c.Now();
  return api::Response::Json({{"version", c.routes.version},
                              {"started", FormatIsoTimeUtc(c.started_unix_ms)},
                              {"started_unix_ms", c.started_unix_ms},
                              {"now", FormatIsoTimeUtc(now)},
                              {"now_unix_ms", now},
                              {"uptime_s", static_cast<double>(now - c.started_unix_ms) / 1000.0},
                              {"machines", c.config().machines.size()},
                              {"jobs", std::move(jobs)},
                              {"jobs_total", total}});
}

Reply GetEvents(const Context& c, const api::Request& request) {
  FDM_RETURN_IF_ERROR(CheckQuery(request, {}));
  return api::Response::EventStream(c.routes.events);
}

}  // namespace
}  // namespace internal

Status AddRoutes(api::Router& router, RoutesContext context) {
  if (context.store == nullptr || context.control == nullptr || context.events == nullptr ||
      context.config == nullptr) {
    return Status::InvalidArgument(
        "the routes need a job store, the daemon's control, an event topic and the "
        "configuration");
  }
  auto shared = std::make_shared<internal::Context>();
  shared->routes = std::move(context);
  shared->started_unix_ms = shared->routes.started_unix_ms.value_or(shared->Now());
  std::shared_ptr<const internal::Context> c = shared;
  FDM_RETURN_IF_ERROR(internal::Add(router, "GET", "/v1/status", c, internal::GetStatus));
  FDM_RETURN_IF_ERROR(internal::Add(router, "GET", "/v1/events", c, internal::GetEvents));
  FDM_RETURN_IF_ERROR(internal::AddPartRoutes(router, c));
  FDM_RETURN_IF_ERROR(internal::AddJobRoutes(router, c));
  FDM_RETURN_IF_ERROR(internal::AddCalibrationRoutes(router, c));
  FDM_RETURN_IF_ERROR(internal::AddProgramRoutes(router, c));
  FDM_RETURN_IF_ERROR(internal::AddDriveRoutes(router, c));
  return internal::AddMachineRoutes(router, c);
}

}  // namespace fdm::routes
