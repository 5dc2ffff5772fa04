// AddRoutes: fdmd's API endpoints (v1, docs/API.md "Endpoints") on an api::Router: the status,
// part uploads, job submission, the job list and detail, pause, resume, cancel and delete, the
// machines and their plates, and the event stream. JSON in and out, every error in the API's one
// shape. The handlers read and change the job store directly and ask the running daemon
// (DaemonControl) for what only it knows or does: the machines' live state, a job's progress, and
// the operations that reach a build in progress.
//
// Input is checked before anything is written: ids are positive decimal integers, names pass
// api::IsSafeName, JSON bodies may hold only the members an endpoint names (an unknown key is a
// 400 naming it), uploaded and referenced parts must be readable STL with facets, and a refused
// request leaves the store as it was. Parts are stored by hash, so no name from a request ever
// becomes a path.
//
// The routes publish a "job" event (event_data.h) for the changes they make themselves
// (a submission, a deletion) and a "machine" event for a plate confirmed clear; state changes the
// daemon makes are the daemon's to publish.
//
// Thread-safety: the handlers use the one JobStore connection of the context, so the router's
// handlers must run on one thread at a time (fdmd runs its API io_context on one thread).
// REQUIRES: every pointer of the context outlives the router and the server it is given to.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "fdm/api/event_topic.h"
#include "fdm/api/router.h"
#include "fdm/common/status.h"
#include "fdm/daemon/config.h"
#include "fdm/jobstore/job_store.h"
#include "fdm/routes/daemon_control.h"

namespace fdm::routes {

// The bound on the "actor" member a request may name itself by (bytes of UTF-8, no control
// characters); without one, a change is made by "api".
inline constexpr size_t kMaxActorBytes = 64;

struct RoutesContext {
  jobstore::JobStore* store = nullptr;      // REQUIRES: not null
  DaemonControl* control = nullptr;         // REQUIRES: not null
  std::shared_ptr<api::EventTopic> events;  // REQUIRES: not null
  const daemon::Config* config = nullptr;   // REQUIRES: not null
  // Milliseconds since the Unix epoch; the system clock when empty.
  std::function<int64_t()> clock;
  std::string version;  // fdmd's version, for GET /v1/status
  // When fdmd started, for the uptime; none: the time AddRoutes is called.
  std::optional<int64_t> started_unix_ms;
};

// Registers every endpoint on `router`. InvalidArgument when a pointer of the context is null;
// the router's own error when a route cannot be added (a route of the same shape exists).
Status AddRoutes(api::Router& router, RoutesContext context);

}  // namespace fdm::routes
