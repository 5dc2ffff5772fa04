// The job endpoints: submit, list, detail, pause, resume, cancel, delete.
#include <fmt/format.h>

#include "fdm/common/input_file.h"
#include "fdm/routes/event_data.h"
#include "fdm/routes/iso_time.h"
#include "job_json.h"
#include "json_input.h"
#include "route_context.h"
#include "stl_check.h"

namespace fdm::routes::internal {
namespace {

using jobstore::JobState;

// PATH_MAX: a longer path cannot be opened.
constexpr size_t kMaxPathBytes = 4096;

// A part of a submission: stored already (hash) or a file on the server (path).
struct PartRequest {
  std::string name;
  std::string hash;  // empty for a path
  std::string path;  // empty for a hash
  std::optional<std::array<double, 3>> corner_mm;
};

struct SubmitRequest {
  std::string name;
  std::string machine;
  std::string method = "local";
  int priority = 0;
  bool not_before_given = false;
  std::optional<int64_t> not_before_unix_ms;
  std::vector<PartRequest> parts;
  std::string actor;
};

Result<PartRequest> ParsePart(const json& value, const std::string& path) {
  FDM_RETURN_IF_ERROR(CheckObject(value, path, {"name", "hash", "path", "corner_mm"}));
  PartRequest part;
  const json* name = Find(value, "name");
  if (name == nullptr) {
    return Status::InvalidArgument(fmt::format("{}: the part has no \"name\"", path));
  }
  FDM_ASSIGN_OR_RETURN(part.name, AsString(*name, MemberPath(path, "name")));
  FDM_RETURN_IF_ERROR(CheckName(part.name, MemberPath(path, "name")));
  const json* hash = Find(value, "hash");
  const json* file = Find(value, "path");
  if ((hash == nullptr) == (file == nullptr)) {
    return Status::InvalidArgument(fmt::format(
        "{}: a part names either a stored part (\"hash\") or a file on the server (\"path\"), "
        "{}",
        path, hash ? "not both" : "and has neither"));
  }
  if (hash) {
    FDM_ASSIGN_OR_RETURN(part.hash, AsString(*hash, MemberPath(path, "hash")));
    if (!jobstore::PartStore::IsHash(part.hash)) {
      return Status::InvalidArgument(
          fmt::format("{}: {} is not a part hash (16 lowercase hex digits, as POST /v1/parts "
                      "answers)",
                      MemberPath(path, "hash"), Quote(part.hash)));
    }
  } else {
    FDM_ASSIGN_OR_RETURN(part.path, AsString(*file, MemberPath(path, "path")));
    if (part.path.empty() || part.path.size() > kMaxPathBytes) {
      return Status::InvalidArgument(fmt::format("{}: {} bytes; a path on the server has 1 to {}",
                                                 MemberPath(path, "path"), part.path.size(),
                                                 kMaxPathBytes));
    }
  }
  if (const json* corner = Find(value, "corner_mm")) {
    const std::string where = MemberPath(path, "corner_mm");
    if (!corner->is_array() || corner->size() != 3) {
      return Status::InvalidArgument(
          fmt::format("{}: expected an array of 3 numbers (x, y, z in mm), found {}", where,
                      corner->is_array() ? fmt::format("{} elements", corner->size())
                                         : std::string(TypeName(*corner))));
    }
    std::array<double, 3> xyz{};
    for (size_t k = 0; k < 3; ++k) {
      FDM_ASSIGN_OR_RETURN(xyz[k], AsFiniteNumber((*corner)[k], fmt::format("{}[{}]", where, k)));
    }
    part.corner_mm = xyz;
  }
  return part;
}

Result<SubmitRequest> ParseSubmit(const json& body) {
  FDM_RETURN_IF_ERROR(CheckObject(
      body, "", {"name", "machine", "method", "priority", "not_before", "parts", "actor"}));
  SubmitRequest r;
  FDM_ASSIGN_OR_RETURN(r.actor, ActorOf(body));
  for (const char* key : {"name", "machine", "parts"}) {
    if (Find(body, key) == nullptr) {
      return Status::InvalidArgument(fmt::format("the body has no \"{}\"", key));
    }
  }
  FDM_ASSIGN_OR_RETURN(r.name, AsString(body["name"], "name"));
  FDM_RETURN_IF_ERROR(CheckName(r.name, "name"));
  FDM_ASSIGN_OR_RETURN(r.machine, AsString(body["machine"], "machine"));
  FDM_RETURN_IF_ERROR(CheckName(r.machine, "machine"));
  if (const json* method = Find(body, "method")) {
    FDM_ASSIGN_OR_RETURN(r.method, AsString(*method, "method"));
    if (r.method != "local" && r.method != "conventional" && r.method != "uniform") {
      return Status::InvalidArgument(
          fmt::format("method: {} is not local, conventional or uniform", Quote(r.method)));
    }
  }
  if (const json* priority = Find(body, "priority")) {
    FDM_ASSIGN_OR_RETURN(const int64_t p, AsInteger(*priority, "priority", jobstore::kMinPriority,
                                                    jobstore::kMaxPriority));
    r.priority = static_cast<int>(p);
  }
  if (const json* not_before = Find(body, "not_before")) {
    r.not_before_given = true;
    if (!not_before->is_null()) {
      FDM_ASSIGN_OR_RETURN(const std::string text, AsString(*not_before, "not_before"));
      Result<int64_t> at = ParseIsoTime(text);
      if (!at) return Status::InvalidArgument("not_before: " + at.error().message());
      r.not_before_unix_ms = *at;
    }
  }
  const json& parts = body["parts"];
  if (!parts.is_array() || parts.empty() || parts.size() > jobstore::kMaxPartsPerJob) {
    return Status::InvalidArgument(fmt::format(
        "parts: expected an array of 1 to {} parts, found {}", jobstore::kMaxPartsPerJob,
        parts.is_array() ? fmt::format("{} parts", parts.size()) : std::string(TypeName(parts))));
  }
  for (size_t i = 0; i < parts.size(); ++i) {
    FDM_ASSIGN_OR_RETURN(PartRequest part, ParsePart(parts[i], fmt::format("parts[{}]", i)));
    r.parts.push_back(std::move(part));
  }
  return r;
}

std::string MachineList(const daemon::Config& config) {
  std::vector<std::string_view> names;
  for (const daemon::MachineConfig& m : config.machines) names.push_back(m.name);
  return fmt::format("{}", fmt::join(names, ", "));
}

// The job's detail with its progress, as GET /v1/jobs/{id} answers.
Result<json> Detail(const Context& c, jobstore::JobId id) {
  FDM_ASSIGN_OR_RETURN(const jobstore::JobDetail detail, c.store().Show(id));
  const std::optional<JobProgress> progress = c.control().Progress(id);
  json out = JobDetailJson(detail, progress);
  out["estimate"] =
      EstimateJson(detail.job, c.control().EstimatedBuildSeconds(id), progress, c.Now());
  return out;
}

Reply PostJob(const Context& c, const api::Request& request) {
  FDM_RETURN_IF_ERROR(CheckQuery(request, {}));
  FDM_ASSIGN_OR_RETURN(const json body, request.Json());
  FDM_ASSIGN_OR_RETURN(SubmitRequest r, ParseSubmit(body));
  const daemon::MachineConfig* machine = c.config().FindMachine(r.machine);
  if (machine == nullptr) {
    return api::Response::Error(400, kUnknownMachine,
                                fmt::format("machine: {} is not configured (machines: {})",
                                            Quote(r.machine), MachineList(c.config())));
  }

  // Every part is found or read and checked before anything is stored, so a refused submission
  // stores nothing; together they stay within the bound on one job's parts.
  const uint64_t limit = c.config().queue.max_parts_bytes;
  uint64_t total = 0;
  for (size_t i = 0; i < r.parts.size(); ++i) {
    if (r.parts[i].hash.empty()) continue;
    FDM_ASSIGN_OR_RETURN(const std::optional<jobstore::StoredPart> stored,
                         c.store().FindPart(r.parts[i].hash));
    if (!stored) {
      return api::Response::Error(
          400, kUnknownPart,
          fmt::format("parts[{}].hash: no stored part {}; upload it first (POST /v1/parts)", i,
                      r.parts[i].hash));
    }
    total += stored->bytes;
  }
  std::vector<std::optional<InputFile>> files(r.parts.size());
  for (size_t i = 0; i < r.parts.size(); ++i) {
    if (r.parts[i].path.empty()) continue;
    const std::string where = fmt::format("parts[{}].path", i);
    Result<InputFile> file = ReadPartFile(r.parts[i].path, limit);
    if (!file) {
      const Status& e = file.error();
      if (e.code() == StatusCode::kOutOfRange) {
        return api::Response::Error(
            413, kPayloadTooLarge, fmt::format("{}: {} (queue.max_parts_mib)", where, e.message()));
      }
      if (e.code() == StatusCode::kInvalidArgument) return e.WithContext(where);
      return api::Response::Error(400, kUnreadablePart, fmt::format("{}: {}", where, e.message()));
    }
    total += file->bytes().size();
    if (total > limit) {
      return api::Response::Error(
          413, kPayloadTooLarge,
          fmt::format("{}: with this file the job's parts hold {}, over the limit of {} on one "
                      "job's parts (queue.max_parts_mib)",
                      where, DescribeByteCount(total), DescribeByteCount(limit)));
    }
    Result<StlSummary> stl = CheckStl(file->bytes(), r.parts[i].path);
    if (!stl) {
      return api::Response::Error(400, kBadStl,
                                  fmt::format("{}: {}", where, stl.error().message()));
    }
    files[i] = std::move(*file);
  }

  jobstore::NewJob job;
  job.name = r.name;
  job.machine = machine->name;
  job.profile = machine->profile;
  job.method = r.method;
  job.priority = r.priority;
  if (r.not_before_given) {
    job.not_before_unix_ms = r.not_before_unix_ms;
  } else if (c.config().queue.default_not_before) {
    job.not_before_unix_ms = NextLocalTimeOfDay(c.Now(), *c.config().queue.default_not_before);
  }
  for (size_t i = 0; i < r.parts.size(); ++i) {
    jobstore::JobPart part{r.parts[i].name, r.parts[i].hash, 0, r.parts[i].corner_mm};
    if (files[i]) {
      Result<jobstore::StoredPart> stored = c.store().StorePart(files[i]->bytes());
      if (!stored) return stored.error().WithContext(fmt::format("parts[{}].path", i));
      part.hash = stored->hash;
      files[i].reset();
    }
    job.parts.push_back(std::move(part));
  }
  // The parts were found and measured above; the store checks them again in its transaction.
  FDM_ASSIGN_OR_RETURN(const jobstore::JobId id, c.store().Submit(job, r.actor));
  c.Publish(kJobEventType,
            JobEventData(id, jobstore::JobStateName(JobState::kQueued), "submitted", r.actor));
  c.control().Wake();
  FDM_ASSIGN_OR_RETURN(json out, Detail(c, id));
  api::Response response = api::Response::Json(std::move(out), 201);
  response.headers.emplace_back("Location", fmt::format("/v1/jobs/{}", id));
  return response;
}

Reply ListJobs(const Context& c, const api::Request& request) {
  FDM_RETURN_IF_ERROR(CheckQuery(request, {"state", "machine", "limit", "before"}));
  jobstore::ListQuery query;
  if (const auto states = request.Query("state")) {
    std::string_view rest = *states;
    while (true) {
      const size_t comma = rest.find(',');
      const std::string_view item = rest.substr(0, comma);
      const std::optional<JobState> state = jobstore::ParseJobState(item);
      if (!state) {
        std::vector<std::string_view> all;
        for (JobState s : jobstore::kAllJobStates) all.push_back(jobstore::JobStateName(s));
        return Status::InvalidArgument(
            fmt::format("state: {} is not a job state ({})", Quote(item), fmt::join(all, ", ")));
      }
      query.states.push_back(*state);
      if (comma == std::string_view::npos) break;
      rest.remove_prefix(comma + 1);
    }
  }
  if (const auto machine = request.Query("machine")) {
    FDM_RETURN_IF_ERROR(CheckName(*machine, "machine"));
    query.machine = std::string(*machine);
  }
  if (const auto limit = request.Query("limit")) {
    FDM_ASSIGN_OR_RETURN(const int64_t n, ParseCount(*limit, "limit", 1, jobstore::kMaxListLimit));
    query.limit = static_cast<size_t>(n);
  }
  if (const auto before = request.Query("before")) {
    FDM_ASSIGN_OR_RETURN(query.before, ParseId(*before, "before"));
  }
  FDM_ASSIGN_OR_RETURN(const jobstore::ListPage page, c.store().List(query));
  json jobs = json::array();
  for (const jobstore::JobRecord& job : page.jobs) jobs.push_back(JobJson(job));
  return api::Response::Json(
      {{"jobs", std::move(jobs)},
       {"next_before", page.next_before ? json(*page.next_before) : json(nullptr)}});
}

Reply GetJob(const Context& c, const api::Request& request) {
  FDM_RETURN_IF_ERROR(CheckQuery(request, {}));
  FDM_ASSIGN_OR_RETURN(const jobstore::JobId id, ParseId(request.Param("id"), "the job id"));
  FDM_ASSIGN_OR_RETURN(json out, Detail(c, id));
  return api::Response::Json(std::move(out));
}

using ControlCall = Status (DaemonControl::*)(JobId, std::string_view);

// POST /v1/jobs/{id}/pause, resume, cancel: the daemon does it; the answer is the job after.
ContextHandler ControlRoute(ControlCall call) {
  return [call](const Context& c, const api::Request& request) -> Reply {
    FDM_RETURN_IF_ERROR(CheckQuery(request, {}));
    FDM_ASSIGN_OR_RETURN(const jobstore::JobId id, ParseId(request.Param("id"), "the job id"));
    FDM_ASSIGN_OR_RETURN(const std::string actor, OptionalActor(request));
    FDM_RETURN_IF_ERROR((c.control().*call)(id, actor));
    FDM_ASSIGN_OR_RETURN(json out, Detail(c, id));
    return api::Response::Json(std::move(out));
  };
}

Reply DeleteJob(const Context& c, const api::Request& request) {
  FDM_RETURN_IF_ERROR(CheckQuery(request, {}));
  FDM_ASSIGN_OR_RETURN(const jobstore::JobId id, ParseId(request.Param("id"), "the job id"));
  FDM_ASSIGN_OR_RETURN(const std::string actor, OptionalActor(request));
  FDM_RETURN_IF_ERROR(c.store().Delete(id));
  c.Publish(kJobEventType, JobEventData(id, kDeletedState, "deleted", actor));
  return api::Response::Json({{"deleted", id}});
}

}  // namespace

Status AddJobRoutes(api::Router& router, const std::shared_ptr<const Context>& context) {
  FDM_RETURN_IF_ERROR(Add(router, "POST", "/v1/jobs", context, PostJob));
  FDM_RETURN_IF_ERROR(Add(router, "GET", "/v1/jobs", context, ListJobs));
  FDM_RETURN_IF_ERROR(Add(router, "GET", "/v1/jobs/{id}", context, GetJob));
  FDM_RETURN_IF_ERROR(Add(router, "DELETE", "/v1/jobs/{id}", context, DeleteJob));
  FDM_RETURN_IF_ERROR(
      Add(router, "POST", "/v1/jobs/{id}/pause", context, ControlRoute(&DaemonControl::Pause)));
  FDM_RETURN_IF_ERROR(
      Add(router, "POST", "/v1/jobs/{id}/resume", context, ControlRoute(&DaemonControl::Resume)));
  return Add(router, "POST", "/v1/jobs/{id}/cancel", context, ControlRoute(&DaemonControl::Cancel));
}

}  // namespace fdm::routes::internal
