// fdmctl's job commands against fdmd: submit, jobs, show, pause, resume, cancel, delete and
// plate-clear. Each is a thin client of one or two endpoints (docs/FDMCTL.md lists them); the
// connection, the errors and the exit codes are daemon_client.h's.
#include <fmt/format.h>

#include <chrono>
#include <filesystem>
#include <thread>

#include "commands.h"
#include "daemon_client.h"
#include "fdm/api/safe_name.h"
#include "fdm/api/url.h"
#include "fdm/common/input_file.h"
#include "fdm/common/units.h"
#include "fdm/daemon/config.h"
#include "job_flags.h"
#include "job_follow.h"
#include "job_text.h"
#include "progress_bar.h"
#include "start_time.h"

namespace fdm::cli {
namespace {

using nlohmann::json;

// The largest part fdmd can be configured to take (queue.max_parts_mib at its most). fdmd
// refuses a part over its own configured limit itself (413, with both sizes).
constexpr uint64_t kMaxUploadBytes = uint64_t{daemon::kMostMaxPartsMib} << 20;
constexpr size_t kMaxPartsPerJob = 64;  // fdmd's bound on one job's parts
constexpr int kMinPriority = -1000, kMaxPriority = 1000;
// How long pause and cancel wait for the machine to stop before they answer.
constexpr auto kSettleWait = std::chrono::seconds(10);

std::string Target(std::string_view path, int64_t id, std::string_view action = "") {
  return fmt::format("{}/{}{}{}", path, id, action.empty() ? "" : "/", action);
}

Result<int64_t> OneJob(const Args& args) {
  if (args.positional().size() != 1) {
    return Status::InvalidArgument(args.positional().empty()
                                       ? "name the job: its id, as fdmctl jobs lists"
                                       : "give one job id");
  }
  return ParseJobId(args.positional().front());
}

// ---------------------------------------------------------------------------------------------
// submit

const std::vector<FlagSpec> kSubmitFlags = {
    {"machine", true, "the configured machine to build on", "NAME", "", /*required=*/true},
    {"method", true, "slicing method: local, conventional or uniform", "METHOD", "local"},
    {"priority", true, "higher runs first, -1000 to 1000", "N", "0"},
    {"not-before", true, "start no earlier than TIME (below)", "TIME"},
    {"name", true, "the job's name (default: the first file's name without .stl)", "NAME"},
    {"corner", true, "the next part's lowest corner, with units (once per part)", "X,Y,Z"},
    {"follow", false, "then follow the job as status --follow does", ""},
};

constexpr const char* kSubmitHelp =
    "Usage: fdmctl submit PART.stl [PART.stl ...] --machine NAME [OPTIONS]\n"
    "\n"
    "Uploads each part to fdmd (POST /v1/parts: read here, at most 4 GiB each, and checked as\n"
    "STL by fdmd within its queue.max_parts_mib) and submits one job of them (POST /v1/jobs).\n"
    "Prints the job's id and what it waits for; with --follow, follows it to its end and exits\n"
    "as status --follow does.\n"
    "A part with bad data is refused by fdmd with bad_stl (exit 65) and no job is made.\n"
    "\n"
    "--not-before TIME: \"02:00\" (the next time the local clock reads 02:00), "
    "\"2026-12-17T02:00\"\n"
    "(local time; \":SS\" may follow), ISO 8601 with a zone (\"2026-12-17T02:00+01:00\", "
    "\"...Z\"),\n"
    "or \"now\" (may start at once). Without it, fdmd's queue.default_not_before_local applies.\n"
    "--corner X,Y,Z: where a part's lowest corner goes, each length with its unit\n"
    "(\"10mm,20mm,0mm\", \"1in,1in,0in\"); give it once per part, in order, or not at all (fdmd\n"
    "places the parts in a row).\n"
    "\n";

// A name fdmd takes (api::IsSafeName) made from a file name: other bytes become '_'.
std::string SafeNameFrom(std::string_view text) {
  std::string name;
  for (char c : text.substr(0, api::kMaxSafeNameLength)) {
    const bool ok = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
                    c == '.' || c == '_' || c == '-';
    name += ok ? c : '_';
  }
  if (name.empty()) return "part";
  if (name[0] == '.' || name[0] == '-') name[0] = '_';
  return name;
}

std::string StemOf(const std::string& part_name) {
  std::string stem = part_name;
  if (stem.size() > 4) {
    std::string ext = stem.substr(stem.size() - 4);
    for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (ext == ".stl") stem.resize(stem.size() - 4);
  }
  return stem;
}

Result<std::vector<json>> Corners(const Args& args, size_t parts) {
  std::vector<json> out;
  for (const std::string& corner : args.GetAll("corner")) {
    const std::vector<std::string> xyz = SplitCommas(corner);
    if (xyz.size() != 3) {
      return Status::InvalidArgument(
          fmt::format("--corner '{}': give X,Y,Z, each with its unit (10mm,20mm,0mm)", corner));
    }
    json mm = json::array();
    for (const std::string& v : xyz) {
      Result<Length> l = ParseLength(v);
      if (!l) return l.error().WithContext(fmt::format("--corner '{}'", corner));
      mm.push_back(l->mm());
    }
    out.push_back(std::move(mm));
  }
  if (!out.empty() && out.size() != parts) {
    return Status::InvalidArgument(
        fmt::format("--corner was given {} times for {} parts: give it once per part, in order, "
                    "or not at all",
                    out.size(), parts));
  }
  return out;
}

Result<int> Priority(const Args& args) {
  const std::string text = args.Get("priority").value_or("0");
  char* end = nullptr;
  const long v = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || v < kMinPriority || v > kMaxPriority) {
    return Status::InvalidArgument(fmt::format(
        "--priority: '{}' is not a whole number from {} to {}", text, kMinPriority, kMaxPriority));
  }
  return static_cast<int>(v);
}

Result<std::string> SafeFlag(const Args& args, const std::string& flag) {
  const std::string value = args.Get(flag).value_or("");
  if (!api::IsSafeName(value)) {
    return Status::InvalidArgument(fmt::format(
        "--{}: '{}' is not a name fdmd takes (1 to {} of A-Z a-z 0-9 . _ -, not starting with . "
        "or -)",
        flag, value, api::kMaxSafeNameLength));
  }
  return value;
}

// The submission from the flags, checked before any part is read or uploaded.
Result<json> SubmitBody(const Args& args) {
  const std::vector<std::string>& files = args.positional();
  if (files.empty()) return Status::InvalidArgument("no STL file given (see --help)");
  if (files.size() > kMaxPartsPerJob) {
    return Status::InvalidArgument(
        fmt::format("{} parts given: a job has at most {}", files.size(), kMaxPartsPerJob));
  }
  json body;
  FDM_ASSIGN_OR_RETURN(const std::string machine, SafeFlag(args, "machine"));
  body["machine"] = machine;
  const std::string method = args.Get("method").value_or("local");
  if (method != "local" && method != "conventional" && method != "uniform") {
    return Status::InvalidArgument(
        fmt::format("--method: '{}' is not local, conventional or uniform", method));
  }
  body["method"] = method;
  FDM_ASSIGN_OR_RETURN(body["priority"], Priority(args));
  if (args.Has("name")) {
    FDM_ASSIGN_OR_RETURN(body["name"], SafeFlag(args, "name"));
  } else {
    body["name"] = StemOf(SafeNameFrom(std::filesystem::path(files.front()).filename().string()));
  }
  if (auto text = args.Get("not-before")) {
    FDM_ASSIGN_OR_RETURN(const std::optional<int64_t> at,
                         ParseStartTime("not-before", *text, NowUnixMs()));
    body["not_before"] = at ? json(FormatUtc(*at)) : json(nullptr);
  }
  FDM_ASSIGN_OR_RETURN(const std::vector<json> corners, Corners(args, files.size()));
  body["parts"] = json::array();
  for (size_t i = 0; i < files.size(); ++i) {
    json part = {{"name", SafeNameFrom(std::filesystem::path(files[i]).filename().string())}};
    if (!corners.empty()) part["corner_mm"] = corners[i];
    body["parts"].push_back(std::move(part));
  }
  body["actor"] = Actor();
  return body;
}

Status PartTooLarge(const std::string& path, const std::string& size) {
  return Status::OutOfRange(fmt::format(
      "{}: {}, over the largest part fdmd takes ({}: queue.max_parts_mib is at most {} MiB)", path,
      size, DescribeByteCount(kMaxUploadBytes), daemon::kMostMaxPartsMib));
}

// A part's bytes, read within kMaxUploadBytes. A regular file over it is refused with its size
// before it is read.
Result<InputFile> ReadPart(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_regular_file(path, ec)) {
    const uintmax_t size = std::filesystem::file_size(path, ec);
    if (!ec && size > kMaxUploadBytes) return PartTooLarge(path, DescribeByteCount(size));
  }
  Result<InputFile> file = InputFile::Read(path, kMaxUploadBytes);
  if (!file && file.error().code() == StatusCode::kOutOfRange) {
    return PartTooLarge(path, "more than " + DescribeByteCount(kMaxUploadBytes));
  }
  return file;
}

// The machine --machine names, before anything is uploaded.
Result<json> SubmitMachine(DaemonClient& client, const std::string& name) {
  Result<json> machine = client.Get("/v1/machines/" + api::PercentEncode(name));
  if (!machine && machine.error().code() == StatusCode::kNotFound) {
    return Status::InvalidArgument(
        fmt::format("--machine: {} (fdmctl status lists the machines)", machine.error().message()));
  }
  return machine;
}

Result<int> Submit(const Args& args, DaemonClient& client) {
  FDM_ASSIGN_OR_RETURN(json body, SubmitBody(args));
  FDM_ASSIGN_OR_RETURN(const json machine, SubmitMachine(client, StringOf(body, "machine")));
  const bool as_json = args.Has("json");
  json uploads = json::array();
  for (size_t i = 0; i < args.positional().size(); ++i) {
    const std::string& path = args.positional()[i];
    json& part = body["parts"][i];
    FDM_ASSIGN_OR_RETURN(const InputFile file, ReadPart(path));
    const std::string name = StringOf(part, "name");
    Result<json> up = client.Upload("/v1/parts?name=" + api::PercentEncode(name), file.bytes());
    // fdmd's message names the part; the path is added when it says more.
    if (!up) return name == path ? up.error() : up.error().WithContext(path);
    part["hash"] = StringOf(*up, "hash");
    if (!as_json) {
      fmt::print("uploaded {}: {} facets ({} STL, {} bytes), part {}\n", path, IntOf(*up, "facets"),
                 StringOf(*up, "format"), IntOf(*up, "bytes"), StringOf(*up, "hash"));
    }
    uploads.push_back(std::move(*up));
  }
  FDM_ASSIGN_OR_RETURN(const json job, client.Call("POST", "/v1/jobs", body));
  const int64_t id = IntOf(job, "id");
  const bool follow = args.Has("follow");
  if (as_json) {
    PrintJson({{"uploads", std::move(uploads)}, {"job", job}}, /*one_line=*/follow);
  } else {
    const int64_t now = NowUnixMs();
    fmt::print("job {} ({}) submitted to {}: {}\n", id, StringOf(job, "name"),
               StringOf(job, "machine"), JobSituation(job, &machine, now));
    if (const int64_t at = IntOf(job, "not_before_unix_ms", 0); at > 0) {
      fmt::print("  it starts no earlier than {} (local time){}\n", FormatLocal(at),
                 at <= now ? ", which has passed" : "");
    }
    fmt::print("  {}\n", MachineSummary(machine));
    std::fflush(stdout);
  }
  if (!follow) return kExitOk;
  return FollowJobs(client, {id}, FollowOptionsForStdout(as_json));
}

// ---------------------------------------------------------------------------------------------
// jobs

const std::vector<FlagSpec> kJobsFlags = {
    {"state", true, "only jobs in these states (listed above)", "A,B"},
    {"machine", true, "only the jobs of this machine", "NAME"},
    {"limit", true, "at most N jobs (with --all: N per request)", "N"},
    {"all", false, "every job, asking for older ones until there are none", ""},
};

constexpr const char* kJobsHelp =
    "Usage: fdmctl jobs [--state A,B] [--machine NAME] [--limit N] [--all]\n"
    "\n"
    "Lists fdmd's jobs, the newest first (GET /v1/jobs): id, name, state, machine, method,\n"
    "priority, start time, last change (local time) and, for a job on a machine, its progress.\n"
    "States: queued, slicing, ready, printing, paused, done, failed, cancelled, interrupted.\n"
    "Without --limit, fdmd's page size applies; without --all, a note says when older jobs\n"
    "are not listed.\n"
    "\n";

std::string ShortLocal(const json& job, std::string_view key) {
  const int64_t ms = IntOf(job, key, 0);
  return ms > 0 ? FormatLocal(ms).substr(0, 16) : "-";
}

std::string Cut(std::string text, size_t width) {
  if (text.size() > width) text = text.substr(0, width - 1) + "~";
  return text;
}

// The progress column: "42% z 51/121" for a job on a machine.
std::string ProgressCell(DaemonClient& client, const json& job) {
  const std::string state = StringOf(job, "state");
  if (state != "printing" && state != "paused") return "";
  Result<json> detail = client.Get(Target("/v1/jobs", IntOf(job, "id")));
  if (!detail) return "?";
  const json* p = MemberOf(*detail, "progress");
  const std::optional<BuildProgress> progress = p ? ProgressFromJson(*p) : std::nullopt;
  if (!progress) return "";
  return fmt::format("{:.0f}% z {}/{}", Fraction(*progress) * 100,
                     std::min(progress->z_step + 1, progress->z_steps), progress->z_steps);
}

Result<int> Jobs(const Args& args, DaemonClient& client) {
  if (!args.positional().empty()) {
    return Status::InvalidArgument(
        fmt::format("unexpected argument '{}' (see --help)", args.positional().front()));
  }
  std::string query;
  for (const char* key : {"state", "machine", "limit"}) {
    if (auto v = args.Get(key)) {
      query += fmt::format("{}{}={}", query.empty() ? "?" : "&", key, api::PercentEncode(*v));
    }
  }
  const bool as_json = args.Has("json");
  const bool all = args.Has("all");
  json rows = json::array();
  json next = nullptr;
  size_t listed = 0;
  std::optional<int64_t> before;
  do {
    const std::string target =
        "/v1/jobs" + query +
        (before ? fmt::format("{}before={}", query.empty() ? "?" : "&", *before) : "");
    // A wrong --state, --machine or --limit is a 400 whose message names the parameter.
    FDM_ASSIGN_OR_RETURN(const json page, client.Get(target));
    const json* jobs = MemberOf(page, "jobs");
    next = page.value("next_before", json(nullptr));
    before = next.is_number_integer() ? std::optional<int64_t>(next.get<int64_t>()) : std::nullopt;
    if (!jobs || !jobs->is_array()) break;
    for (const json& job : *jobs) {
      if (as_json) {
        rows.push_back(job);
        continue;
      }
      if (listed++ == 0) {
        fmt::print("{:>5}  {:<20} {:<11} {:<12} {:<12} {:>5}  {:<16}  {:<16}  {}\n", "id", "name",
                   "state", "machine", "method", "prio", "not before", "updated", "progress");
      }
      fmt::print("{:>5}  {:<20} {:<11} {:<12} {:<12} {:>5}  {:<16}  {:<16}  {}\n", IntOf(job, "id"),
                 Cut(StringOf(job, "name"), 20), StringOf(job, "state"),
                 Cut(StringOf(job, "machine"), 12), StringOf(job, "method"), IntOf(job, "priority"),
                 ShortLocal(job, "not_before_unix_ms"), ShortLocal(job, "updated_unix_ms"),
                 ProgressCell(client, job));
    }
  } while (all && before);
  if (as_json) {
    PrintJson({{"jobs", std::move(rows)}, {"next_before", all ? json(nullptr) : next}});
  } else if (listed == 0) {
    fmt::print("no jobs{}\n", query.empty() ? "" : " match");
  } else if (before) {
    fmt::print("(older jobs are not listed: --all lists every one)\n");
  }
  return kExitOk;
}

// ---------------------------------------------------------------------------------------------
// show

constexpr const char* kShowHelp =
    "Usage: fdmctl show JOB\n"
    "\n"
    "Shows a job (GET /v1/jobs/{id}): its settings, parts, every state change (local time,\n"
    "from -> to, reason, who) and its checkpoints; for a job on a machine, its progress.\n"
    "\n";

std::string CornerText(const json& part) {
  const json* c = MemberOf(part, "corner_mm");
  if (!c || !c->is_array() || c->size() != 3) return "placed in a row";
  return fmt::format("corner at ({:g}, {:g}, {:g}) mm", (*c)[0].get<double>(),
                     (*c)[1].get<double>(), (*c)[2].get<double>());
}

void PrintShow(const json& job) {
  const int64_t now = NowUnixMs();
  const int64_t id = IntOf(job, "id");
  fmt::print("job {} ({})\n", id, StringOf(job, "name"));
  fmt::print("  state       {}\n", JobSituation(job, nullptr, now));
  fmt::print("  machine     {} (profile {}), method {}, priority {}\n", StringOf(job, "machine"),
             StringOf(job, "profile"), StringOf(job, "method"), IntOf(job, "priority"));
  const int64_t not_before = IntOf(job, "not_before_unix_ms", 0);
  fmt::print("  not before  {}\n", not_before > 0 ? FormatLocal(not_before) : "-");
  fmt::print("  created     {}\n", FormatLocal(IntOf(job, "created_unix_ms")));
  fmt::print("  updated     {}\n", FormatLocal(IntOf(job, "updated_unix_ms")));
  if (const json* parts = MemberOf(job, "parts"); parts && parts->is_array()) {
    fmt::print("parts ({})\n", parts->size());
    for (const json& p : *parts) {
      fmt::print("  {:<24} {:>10} bytes  {}  {}\n", StringOf(p, "name"), IntOf(p, "bytes"),
                 StringOf(p, "hash"), CornerText(p));
    }
  }
  if (const json* events = MemberOf(job, "events"); events && events->is_array()) {
    fmt::print("events ({})\n", events->size());
    for (const json& e : *events) {
      const std::string from = StringOf(e, "from");
      const std::string change = (from.empty() ? "" : from + " ") + "-> " + StringOf(e, "to");
      fmt::print("  {}  {:<24} {} ({})\n", FormatLocal(IntOf(e, "at_unix_ms")), change,
                 StringOf(e, "reason"), StringOf(e, "actor"));
    }
  }
  const json* steps = MemberOf(job, "steps");
  const json* checkpoint = MemberOf(job, "checkpoint");
  if (steps && steps->is_array() && !steps->empty() && checkpoint) {
    fmt::print("checkpoints   {} z steps recorded; the last: command {} in z step {}, at {}\n",
               steps->size(), IntOf(*checkpoint, "command_index"), IntOf(*checkpoint, "z_step") + 1,
               FormatLocal(IntOf(*checkpoint, "at_unix_ms")));
  } else {
    fmt::print("checkpoints   none\n");
  }
  if (const json* p = MemberOf(job, "progress")) {
    if (auto progress = ProgressFromJson(*p)) {
      fmt::print("progress      {}\n", ProgressWords(*progress, now));
    }
  }
}

Result<int> Show(const Args& args, DaemonClient& client) {
  FDM_ASSIGN_OR_RETURN(const int64_t id, OneJob(args));
  FDM_ASSIGN_OR_RETURN(const json job, client.Get(Target("/v1/jobs", id)));
  args.Has("json") ? PrintJson(job) : PrintShow(job);
  return kExitOk;
}

// ---------------------------------------------------------------------------------------------
// pause, resume, cancel, delete

constexpr const char* kPauseHelp =
    "Usage: fdmctl pause JOB\n"
    "\n"
    "Pauses a printing job at its next safe point, the end of the z step being built; the\n"
    "machine holds the build. Waits up to 10 s for the machine to stop, then prints the job's\n"
    "state. A job that is not printing is refused (exit 1, HTTP 409).\n"
    "\n";
constexpr const char* kResumeHelp =
    "Usage: fdmctl resume JOB\n"
    "\n"
    "Continues a paused job, or rebuilds an interrupted one from its last completed z step\n"
    "(after homing and heating; check the machine and the part first). Any other job is refused\n"
    "(exit 1, HTTP 409): a done job cannot be resumed.\n"
    "\n";
constexpr const char* kCancelHelp =
    "Usage: fdmctl cancel JOB\n"
    "\n"
    "Cancels an unfinished job; a build in progress is aborted on the machine first (ahead of\n"
    "every queued command). Waits up to 10 s for the machine to confirm, then prints the job's\n"
    "state. A done or cancelled job is refused (exit 1, HTTP 409).\n"
    "\n";
constexpr const char* kDeleteHelp =
    "Usage: fdmctl delete JOB\n"
    "\n"
    "Deletes a done, failed or cancelled job with its events and checkpoints. Any other job is\n"
    "refused (exit 1, HTTP 409): cancel it first.\n"
    "\n";

// POSTs the operation, then reads the job until it has left `leaving` (the state the operation
// takes it from once the machine has stopped) or kSettleWait has passed.
Result<int> Control(const Args& args, DaemonClient& client, std::string_view action,
                    std::string_view leaving) {
  FDM_ASSIGN_OR_RETURN(const int64_t id, OneJob(args));
  FDM_ASSIGN_OR_RETURN(
      json job, client.Call("POST", Target("/v1/jobs", id, action), json{{"actor", Actor()}}));
  const auto deadline = std::chrono::steady_clock::now() + kSettleWait;
  while (StringOf(job, "state") == leaving && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    FDM_ASSIGN_OR_RETURN(job, client.Get(Target("/v1/jobs", id)));
  }
  if (args.Has("json")) {
    PrintJson(job);
    return kExitOk;
  }
  const std::string machine_name = StringOf(job, "machine");
  Result<json> machine = client.Get("/v1/machines/" + api::PercentEncode(machine_name));
  fmt::print("job {} ({}): {}\n", id, StringOf(job, "name"),
             JobSituation(job, machine ? &*machine : nullptr, NowUnixMs()));
  if (StringOf(job, "state") == leaving) {
    fmt::print("  {} has not stopped yet: fdmctl status {} --follow shows when it has\n",
               machine_name, id);
  }
  return kExitOk;
}

Result<int> Delete(const Args& args, DaemonClient& client) {
  FDM_ASSIGN_OR_RETURN(const int64_t id, OneJob(args));
  FDM_ASSIGN_OR_RETURN(const json out,
                       client.Call("DELETE", Target("/v1/jobs", id), json{{"actor", Actor()}}));
  args.Has("json") ? PrintJson(out) : fmt::print("job {} deleted\n", id);
  return kExitOk;
}

// ---------------------------------------------------------------------------------------------
// plate-clear

constexpr const char* kPlateHelp =
    "Usage: fdmctl plate-clear MACHINE\n"
    "\n"
    "Confirms that the machine's build plate is clear (the last part taken off), so the next job\n"
    "may start on it when fdmd requires a clear plate (queue.require_plate_clear).\n"
    "\n";

Result<int> PlateClear(const Args& args, DaemonClient& client) {
  if (args.positional().size() != 1) {
    return Status::InvalidArgument("name one machine, as fdmctl status lists them");
  }
  const std::string& name = args.positional().front();
  FDM_ASSIGN_OR_RETURN(
      const json machine,
      client.Call("POST", "/v1/machines/" + api::PercentEncode(name) + "/plate-clear",
                  json{{"actor", Actor()}}));
  args.Has("json") ? PrintJson(machine) : fmt::print("{}\n", MachineSummary(machine));
  return kExitOk;
}

}  // namespace

int RunSubmit(const std::vector<std::string>& argv) {
  return RunDaemonCommand("fdmctl submit", argv, kSubmitFlags, kSubmitHelp, Submit);
}

int RunJobs(const std::vector<std::string>& argv) {
  return RunDaemonCommand("fdmctl jobs", argv, kJobsFlags, kJobsHelp, Jobs);
}

int RunShow(const std::vector<std::string>& argv) {
  return RunDaemonCommand("fdmctl show", argv, {}, kShowHelp, Show);
}

int RunPause(const std::vector<std::string>& argv) {
  return RunDaemonCommand("fdmctl pause", argv, {}, kPauseHelp, [](const Args& a, DaemonClient& c) {
    return Control(a, c, "pause", "printing");
  });
}

int RunResume(const std::vector<std::string>& argv) {
  return RunDaemonCommand(
      "fdmctl resume", argv, {}, kResumeHelp,
      [](const Args& a, DaemonClient& c) { return Control(a, c, "resume", ""); });
}

int RunCancel(const std::vector<std::string>& argv) {
  return RunDaemonCommand(
      "fdmctl cancel", argv, {}, kCancelHelp,
      [](const Args& a, DaemonClient& c) { return Control(a, c, "cancel", "printing"); });
}

int RunDelete(const std::vector<std::string>& argv) {
  return RunDaemonCommand("fdmctl delete", argv, {}, kDeleteHelp, Delete);
}

int RunPlateClear(const std::vector<std::string>& argv) {
  return RunDaemonCommand("fdmctl plate-clear", argv, {}, kPlateHelp, PlateClear);
}

}  // namespace fdm::cli
