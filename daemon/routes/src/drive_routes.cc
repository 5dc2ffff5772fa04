// POST /v1/machines/{name}/drive: one direct command to a machine (home, jog, temperature, a test
// road, an uploaded program or a range of its z steps, the emergency stop), checked member by
// member and handed to the daemon's runner, which answers with the machine indices it queued.
#include <fmt/format.h>

#include "json_input.h"
#include "program_uploads.h"

namespace fdm::routes::internal {
namespace {

using Op = DriveRequest::Op;

struct OpSpec {
  std::string_view name;
  Op op;
  std::initializer_list<std::string_view> keys;  // the members it takes, "op" first
};

const OpSpec kOps[] = {
    {"home", Op::kHome, {"op", "axes"}},
    {"jog", Op::kJog, {"op", "dx_mm", "dy_mm", "dz_mm", "speed_mm_s"}},
    {"temperature", Op::kTemperature, {"op", "heater", "target_c", "wait"}},
    {"extrude", Op::kExtrude, {"op", "length_mm", "width_mm", "thickness_mm"}},
    {"program", Op::kProgram, {"op", "program", "from_step", "to_step", "calibration_run"}},
    {"stop", Op::kEmergencyStop, {"op"}},
};

std::string OpNames() {
  std::string names;
  for (const OpSpec& s : kOps) names += fmt::format("{}{}", names.empty() ? "" : ", ", s.name);
  return names;
}

Result<const OpSpec*> FindOp(const json& body) {
  const json* op = Find(body, "op");
  if (op == nullptr) return Status::InvalidArgument(fmt::format("op: required ({})", OpNames()));
  FDM_ASSIGN_OR_RETURN(const std::string name, AsString(*op, "op"));
  for (const OpSpec& s : kOps) {
    if (s.name == name) return &s;
  }
  return Status::InvalidArgument(
      fmt::format("op: {} is not an operation (operations: {})", Quote(name), OpNames()));
}

// The number `key` of `body` into `out`, when it is there.
Status Number(const json& body, std::string_view key, double& out) {
  if (const json* v = Find(body, key)) {
    FDM_ASSIGN_OR_RETURN(out, AsFiniteNumber(*v, key));
  }
  return Status::Ok();
}

Result<uint8_t> Axes(const json& body) {
  const json* v = Find(body, "axes");
  if (v == nullptr) return uint8_t{7};
  FDM_ASSIGN_OR_RETURN(const std::string text, AsString(*v, "axes"));
  uint8_t axes = 0;
  for (char c : text) {
    const size_t at = std::string_view("xyz").find(c);
    const uint8_t bit = at == std::string_view::npos ? 0 : static_cast<uint8_t>(1u << at);
    if (bit == 0 || (axes & bit) != 0) {
      return Status::InvalidArgument(fmt::format(
          "axes: {} must name each of x, y and z at most once (\"xyz\", \"z\")", Quote(text)));
    }
    axes |= bit;
  }
  if (axes == 0) return Status::InvalidArgument("axes: names no axis (\"xyz\", \"xy\", \"z\")");
  return axes;
}

Result<std::string> RequiredString(const json& body, std::string_view key, std::string_view op) {
  const json* v = Find(body, key);
  if (v == nullptr) return Status::InvalidArgument(fmt::format("{}: required for {}", key, op));
  return AsString(*v, key);
}

Status Step(const json& body, std::string_view key, std::optional<uint32_t>& out) {
  if (const json* v = Find(body, key)) {
    FDM_ASSIGN_OR_RETURN(const int64_t n, AsInteger(*v, key, 1, UINT32_MAX));
    out = static_cast<uint32_t>(n);
  }
  return Status::Ok();
}

// The request the body describes. NotFound only for a program hash that was never uploaded.
Result<DriveRequest> ParseDrive(const Context& c, const json& body) {
  if (!body.is_object()) {
    return Status::InvalidArgument(
        fmt::format("the body: expected an object, found {}", TypeName(body)));
  }
  FDM_ASSIGN_OR_RETURN(const OpSpec* spec, FindOp(body));
  FDM_RETURN_IF_ERROR(CheckObject(body, "", spec->keys));
  DriveRequest q;
  q.op = spec->op;
  switch (q.op) {
    case Op::kHome: {
      FDM_ASSIGN_OR_RETURN(q.axes, Axes(body));
      break;
    }
    case Op::kJog:
      FDM_RETURN_IF_ERROR(Number(body, "dx_mm", q.dx_mm));
      FDM_RETURN_IF_ERROR(Number(body, "dy_mm", q.dy_mm));
      FDM_RETURN_IF_ERROR(Number(body, "dz_mm", q.dz_mm));
      FDM_RETURN_IF_ERROR(Number(body, "speed_mm_s", q.speed_mm_s));
      break;
    case Op::kTemperature: {
      FDM_ASSIGN_OR_RETURN(q.heater, RequiredString(body, "heater", spec->name));
      if (q.heater != "liquefier" && q.heater != "chamber") {
        return Status::InvalidArgument(
            fmt::format("heater: {} is not liquefier or chamber", Quote(q.heater)));
      }
      if (Find(body, "target_c") == nullptr) {
        return Status::InvalidArgument("target_c: required for temperature (degrees Celsius)");
      }
      FDM_RETURN_IF_ERROR(Number(body, "target_c", q.target_c));
      if (const json* wait = Find(body, "wait")) {
        if (!wait->is_boolean()) {
          return Status::InvalidArgument(
              fmt::format("wait: expected a boolean, found {}", TypeName(*wait)));
        }
        q.wait = wait->get<bool>();
      }
      break;
    }
    case Op::kExtrude:
      FDM_RETURN_IF_ERROR(Number(body, "length_mm", q.length_mm));
      FDM_RETURN_IF_ERROR(Number(body, "width_mm", q.width_mm));
      FDM_RETURN_IF_ERROR(Number(body, "thickness_mm", q.thickness_mm));
      break;
    case Op::kProgram: {
      FDM_ASSIGN_OR_RETURN(const std::string hash, RequiredString(body, "program", spec->name));
      FDM_RETURN_IF_ERROR(Step(body, "from_step", q.from_step));
      FDM_RETURN_IF_ERROR(Step(body, "to_step", q.to_step));
      if (q.from_step && q.to_step && *q.to_step < *q.from_step) {
        return Status::InvalidArgument(
            fmt::format("to_step: {} is before from_step {}", *q.to_step, *q.from_step));
      }
      if (const json* run = Find(body, "calibration_run")) {
        FDM_ASSIGN_OR_RETURN(q.calibration_run, AsInteger(*run, "calibration_run", 1, INT64_MAX));
      }
      FDM_ASSIGN_OR_RETURN(q.program_path,
                           UploadedProgramPath(c.config().state_directory, hash, "program"));
      break;
    }
    case Op::kEmergencyStop:
      break;
  }
  return q;
}

Reply PostDrive(const Context& c, const api::Request& request) {
  FDM_RETURN_IF_ERROR(CheckQuery(request, {}));
  const std::string_view name = request.Param("name");
  FDM_RETURN_IF_ERROR(CheckName(name, "the machine"));
  if (c.config().FindMachine(name) == nullptr) {
    return Status::NotFound(fmt::format("no machine {} is configured", Quote(name)));
  }
  FDM_ASSIGN_OR_RETURN(const json body, request.Json());
  Result<DriveRequest> q = ParseDrive(c, body);
  if (!q && q.error().code() == StatusCode::kNotFound) {
    return api::Response::Error(404, kUnknownProgram, q.error().message());
  }
  FDM_RETURN_IF_ERROR(q);
  FDM_ASSIGN_OR_RETURN(DriveResult done, c.control().Drive(std::string(name), *q));
  // The daemon names a program by its file; the API names it by its hash.
  if (q->op == Op::kProgram && done.message.rfind(q->program_path, 0) == 0) {
    done.message.replace(0, q->program_path.size(),
                         "program " + std::string(Find(body, "program")->get<std::string>()));
  }
  return api::Response::Json({{"first_index", done.first_index},
                              {"end_index", done.end_index},
                              {"message", done.message}});
}

}  // namespace

Status AddDriveRoutes(api::Router& router, const std::shared_ptr<const Context>& context) {
  return Add(router, "POST", "/v1/machines/{name}/drive", context, PostDrive);
}

}  // namespace fdm::routes::internal
