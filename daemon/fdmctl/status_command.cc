// fdmctl status: fdmd and its machines, or jobs and their progress; --follow follows the jobs
// (job_follow.h) until they end.
#include <fmt/format.h>

#include <algorithm>

#include "commands.h"
#include "daemon_client.h"
#include "fdm/api/url.h"
#include "job_follow.h"
#include "job_text.h"
#include "progress_bar.h"
#include "start_time.h"

namespace fdm::cli {
namespace {

using nlohmann::json;

// The unfinished jobs status --follow follows when no job is named, at most this many.
constexpr int kMaxFollowed = 20;

const std::vector<FlagSpec> kFlags = {
    {"follow", false,
     "follow the jobs until they end (without JOB: the unfinished jobs, at most 20, and those "
     "submitted meanwhile)",
     ""},
};

constexpr const char* kHelp =
    "Usage: fdmctl status [JOB ...] [--follow]\n"
    "\n"
    "Without JOB: fdmd (GET /v1/status: version, uptime, jobs by state) and each machine\n"
    "(GET /v1/machines): its link, what it is doing, its job and whether its plate is confirmed\n"
    "clear. With JOB: the job's state, what it waits for, and its progress on the machine.\n"
    "\n"
    "--follow subscribes to fdmd's events and shows each job until it is done, failed,\n"
    "cancelled or interrupted: on a terminal one line per job is redrawn (a progress bar with\n"
    "percent, z step n of m, commands, elapsed time and ETA with the clock time it ends at) and\n"
    "each state change is printed above it; otherwise a plain line per change, progress at most\n"
    "every 5 s. With --json, one JSON document per line: the jobs' events as fdmd sent them and\n"
    "{\"event\": \"end\", \"data\": JOB} for each. When fdmd restarts, following reconnects\n"
    "(retrying for 5 minutes) and reads the jobs again, saying so. Exits 0 when every job is\n"
    "done, 1 when one ended otherwise (its reason printed); Ctrl-C stops following, never the\n"
    "job, and exits 130.\n"
    "\n"
    "--follow without JOB follows the unfinished jobs (the 20 newest) and every job submitted\n"
    "while it follows, until none is left unfinished; with none at the start it says so and\n"
    "exits 0.\n"
    "\n";

// "2 printing, 5 done (7 in all)", the states in the order a job goes through them.
std::string JobCounts(const json& status) {
  static constexpr const char* kOrder[] = {"queued",      "slicing", "ready", "printing", "paused",
                                           "interrupted", "failed",  "done",  "cancelled"};
  std::string out;
  const json* jobs = MemberOf(status, "jobs");
  for (const char* state : kOrder) {
    const int64_t n = jobs ? IntOf(*jobs, state) : 0;
    if (n > 0) out += fmt::format("{}{} {}", out.empty() ? "" : ", ", n, state);
  }
  const int64_t total = IntOf(status, "jobs_total");
  return out.empty() ? "none" : fmt::format("{} ({} in all)", out, total);
}

Result<int> DaemonStatus(const Args& args, DaemonClient& client) {
  FDM_ASSIGN_OR_RETURN(const json status, client.Get("/v1/status"));
  FDM_ASSIGN_OR_RETURN(const json machines, client.Get("/v1/machines"));
  const json list = machines.value("machines", json::array());
  if (args.Has("json")) {
    PrintJson({{"status", status}, {"machines", list}});
    return kExitOk;
  }
  fmt::print("fdmd {} on {}: up {}, since {}\n", StringOf(status, "version"), client.socket_path(),
             FormatDurationS(NumberOf(status, "uptime_s")),
             FormatLocal(IntOf(status, "started_unix_ms")));
  fmt::print("jobs: {}\n", JobCounts(status));
  fmt::print("{:<16} {:<11} {:<44} {:>5}  {}\n", "machine", "link", "activity", "job", "plate");
  for (const json& m : list) {
    const int64_t job = IntOf(m, "job", 0);
    std::string activity = StringOf(m, "activity");
    if (activity.size() > 44) activity = activity.substr(0, 43) + "~";
    const json* clear = MemberOf(m, "plate_clear");
    std::string plate =
        clear && clear->is_boolean() && clear->get<bool>() ? "clear" : "not confirmed clear";
    // What the machine's own plate sensor says, where it has one.
    if (const std::string sensor = StringOf(m, "plate_sensor");
        !sensor.empty() && sensor != "unknown") {
      plate += fmt::format(" (sensor: {})", sensor);
    }
    fmt::print("{:<16} {:<11} {:<44} {:>5}  {}\n", StringOf(m, "name"), StringOf(m, "link"),
               activity, job ? std::to_string(job) : "-", plate);
    if (const std::string error = StringOf(m, "last_error"); !error.empty()) {
      fmt::print("{:<16} last error: {}\n", "", error);
    }
  }
  return kExitOk;
}

Result<int> JobStatus(const Args& args, DaemonClient& client, const std::vector<int64_t>& ids) {
  json all = json::array();
  for (int64_t id : ids) {
    FDM_ASSIGN_OR_RETURN(json job, client.Get(fmt::format("/v1/jobs/{}", id)));
    if (args.Has("json")) {
      all.push_back(std::move(job));
      continue;
    }
    const std::string state = StringOf(job, "state");
    std::optional<json> machine;
    if (state == "ready" || state == "printing") {
      Result<json> m = client.Get("/v1/machines/" + api::PercentEncode(StringOf(job, "machine")));
      if (m) machine = std::move(*m);
    }
    const int64_t now = NowUnixMs();
    fmt::print("job {} ({}): {}\n", id, StringOf(job, "name"),
               JobSituation(job, machine ? &*machine : nullptr, now));
    if (const json* p = MemberOf(job, "progress")) {
      if (auto progress = ProgressFromJson(*p)) fmt::print("  {}\n", ProgressLine(*progress, now));
    }
  }
  if (args.Has("json")) PrintJson(all.size() == 1 ? all[0] : json{{"jobs", all}});
  return kExitOk;
}

// The unfinished jobs, oldest first, for status --follow without JOB.
Result<std::vector<int64_t>> UnfinishedJobs(DaemonClient& client, bool json_output) {
  bool more = false;
  FDM_ASSIGN_OR_RETURN(std::vector<int64_t> ids, UnfinishedJobIds(client, kMaxFollowed, &more));
  if (more && !json_output) {
    fmt::print(
        "following the {} newest unfinished jobs (name others: fdmctl status JOB "
        "--follow)\n",
        ids.size());
  }
  return ids;
}

Result<int> StatusBody(const Args& args, DaemonClient& client) {
  std::vector<int64_t> ids;
  for (const std::string& text : args.positional()) {
    FDM_ASSIGN_OR_RETURN(const int64_t id, ParseJobId(text));
    ids.push_back(id);
  }
  const bool as_json = args.Has("json");
  if (!args.Has("follow")) {
    return ids.empty() ? DaemonStatus(args, client) : JobStatus(args, client, ids);
  }
  FollowOptions options = FollowOptionsForStdout(as_json);
  if (ids.empty()) {
    FDM_ASSIGN_OR_RETURN(ids, UnfinishedJobs(client, as_json));
    if (ids.empty()) {
      if (!as_json) fmt::print("no unfinished jobs to follow\n");
      return kExitOk;
    }
    options.new_jobs = true;
  }
  return FollowJobs(client, ids, options);
}

}  // namespace

int RunStatus(const std::vector<std::string>& argv) {
  return RunDaemonCommand("fdmctl status", argv, kFlags, kHelp, StatusBody);
}

}  // namespace fdm::cli
