// The machine endpoints: the configured machines with their runners' state and plates, and the
// operator's confirmation that a plate is clear.
#include <fmt/format.h>

#include "fdm/routes/event_data.h"
#include "job_json.h"
#include "json_input.h"
#include "route_context.h"

namespace fdm::routes::internal {
namespace {

const MachineState* StateOf(const std::vector<MachineState>& states, std::string_view name) {
  for (const MachineState& s : states) {
    if (s.name == name) return &s;
  }
  return nullptr;
}

Result<json> OneMachine(const Context& c, const daemon::MachineConfig& machine,
                        const std::vector<MachineState>& states) {
  FDM_ASSIGN_OR_RETURN(const bool clear, c.store().PlateClear(machine.name));
  return MachineJson(machine, StateOf(states, machine.name), clear);
}

// The configured machine the path names: 400 for a name that is not one, 404 for one not
// configured.
Result<const daemon::MachineConfig*> PathMachine(const Context& c, const api::Request& request) {
  const std::string_view name = request.Param("name");
  FDM_RETURN_IF_ERROR(CheckName(name, "the machine"));
  const daemon::MachineConfig* machine = c.config().FindMachine(name);
  if (machine == nullptr) {
    return Status::NotFound(fmt::format("no machine {} is configured", Quote(name)));
  }
  return machine;
}

Reply ListMachines(const Context& c, const api::Request& request) {
  FDM_RETURN_IF_ERROR(CheckQuery(request, {}));
  const std::vector<MachineState> states = c.control().Machines();
  json machines = json::array();
  for (const daemon::MachineConfig& m : c.config().machines) {
    FDM_ASSIGN_OR_RETURN(json one, OneMachine(c, m, states));
    machines.push_back(std::move(one));
  }
  return api::Response::Json({{"machines", std::move(machines)}});
}

Reply GetMachine(const Context& c, const api::Request& request) {
  FDM_RETURN_IF_ERROR(CheckQuery(request, {}));
  FDM_ASSIGN_OR_RETURN(const daemon::MachineConfig* machine, PathMachine(c, request));
  FDM_ASSIGN_OR_RETURN(json out, OneMachine(c, *machine, c.control().Machines()));
  return api::Response::Json(std::move(out));
}

Reply PlateClear(const Context& c, const api::Request& request) {
  FDM_RETURN_IF_ERROR(CheckQuery(request, {}));
  FDM_ASSIGN_OR_RETURN(const daemon::MachineConfig* machine, PathMachine(c, request));
  FDM_ASSIGN_OR_RETURN(const std::string actor, OptionalActor(request));
  FDM_RETURN_IF_ERROR(c.store().ConfirmPlateClear(machine->name, actor));
  c.Publish(kMachineEventType, PlateEventData(machine->name, true, actor));
  c.control().Wake();
  FDM_ASSIGN_OR_RETURN(json out, OneMachine(c, *machine, c.control().Machines()));
  return api::Response::Json(std::move(out));
}

}  // namespace

Status AddMachineRoutes(api::Router& router, const std::shared_ptr<const Context>& context) {
  FDM_RETURN_IF_ERROR(Add(router, "GET", "/v1/machines", context, ListMachines));
  FDM_RETURN_IF_ERROR(Add(router, "GET", "/v1/machines/{name}", context, GetMachine));
  return Add(router, "POST", "/v1/machines/{name}/plate-clear", context, PlateClear);
}

}  // namespace fdm::routes::internal
