#include "drive_client.h"

#include <atomic>
#include <csignal>
#include <cstdio>
#include <thread>

#include <fmt/format.h>

#include "fdm/api/url.h"

namespace fdm::cli {
namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

std::atomic<bool> g_interrupted{false};

extern "C" void OnWaitInterrupt(int) { g_interrupted.store(true); }

// SIGINT sets g_interrupted while it lives; the handler before it comes back after.
class InterruptScope {
 public:
  InterruptScope() {
    g_interrupted.store(false);
    previous_ = std::signal(SIGINT, OnWaitInterrupt);
  }
  ~InterruptScope() { std::signal(SIGINT, previous_ == SIG_ERR ? SIG_DFL : previous_); }
  InterruptScope(const InterruptScope&) = delete;
  InterruptScope& operator=(const InterruptScope&) = delete;

 private:
  void (*previous_)(int) = nullptr;
};

std::string Text(const json& j, const char* key) {
  const auto it = j.find(key);
  return it != j.end() && it->is_string() ? it->get<std::string>() : std::string();
}

// The body of a 2xx answer as JSON, or the error the answer stands for.
Result<json> Answer(const Result<api::ClientResponse>& r, int want) {
  if (!r) return r.error();
  if (r->status != want) return StatusOf(*r);
  return r->Json();
}

}  // namespace

FlagSpec SocketFlag() {
  return {"socket", true, "fdmd's API socket", "PATH", "/run/fdmd/api.sock", false, "FDMD_SOCKET"};
}

Status StatusOf(const api::ClientResponse& r) {
  std::string message;
  std::string code;
  if (Result<json> body = r.Json(); body && body->is_object() && body->contains("error")) {
    const json& e = (*body)["error"];
    if (e.is_object()) {
      code = Text(e, "code");
      message = Text(e, "message");
    }
  }
  if (message.empty()) message = fmt::format("fdmd answered HTTP {}", r.status);
  switch (r.status) {
    case 400:
      return code == "bad_program" ? Status::DataError(message) : Status::InvalidArgument(message);
    case 404:
      return Status::NotFound(message);
    case 409:
      return Status::FailedPrecondition(message);
    case 413:
      return Status::OutOfRange(message);
    case 503:
      return Status::Unavailable(message);
    default:
      return Status::Internal(fmt::format("{} (HTTP {} {})", message, r.status, code));
  }
}

DriveClient::DriveClient(std::string socket, std::string machine)
    : client_(api::ApiClient::Unix(std::move(socket))), machine_(std::move(machine)) {}

Result<UploadedProgram> DriveClient::UploadProgram(std::string_view bytes, std::string_view label) {
  Result<json> body =
      Answer(client_.RequestBytes("POST", "/v1/programs", bytes, "application/octet-stream"), 201);
  if (!body) return body.error().WithContext(label);
  UploadedProgram p;
  p.hash = Text(*body, "program");
  p.commands = body->value("commands", uint64_t{0});
  p.z_steps = body->value("z_steps", uint64_t{0});
  p.estimated_s = body->value("estimated_s", 0.0);
  if (p.hash.empty()) {
    return Status::DataError(fmt::format("{}: fdmd's answer names no program", label));
  }
  return p;
}

Result<MachineView> DriveClient::Machine() {
  FDM_ASSIGN_OR_RETURN(const json m,
                       Answer(client_.Get("/v1/machines/" + api::PercentEncode(machine_)), 200));
  MachineView v;
  v.link = Text(m, "link");
  v.activity = Text(m, "activity");
  v.last_error = Text(m, "last_error");
  if (m.contains("job") && m["job"].is_number_integer()) v.job = m["job"].get<int64_t>();
  if (m.contains("exec_next") && m["exec_next"].is_number_unsigned()) {
    v.exec_next = m["exec_next"].get<uint64_t>();
  }
  if (const json c = m.value("calibration", json()); c.is_object()) {
    CalibrationView r;
    const auto id = [&c](const char* key) {
      const json member = c.value(key, json());
      return member.is_number_integer() ? std::optional<int64_t>(member.get<int64_t>())
                                        : std::nullopt;
    };
    r.run = id("run").value_or(0);
    r.end_index =
        c.value("end_index", json()).is_number_unsigned() ? c["end_index"].get<uint64_t>() : 0;
    r.state = Text(c, "state");
    r.measurements =
        c.value("measurements", json()).is_number_unsigned() ? c["measurements"].get<size_t>() : 0;
    r.first_id = id("first_id");
    r.last_id = id("last_id");
    r.message = Text(c, "message");
    v.calibration = std::move(r);
  }
  return v;
}

Result<DriveQueued> DriveClient::Send(const json& operation) {
  FDM_ASSIGN_OR_RETURN(const MachineView before, Machine());
  FDM_ASSIGN_OR_RETURN(
      const json r,
      Answer(client_.Request("POST", "/v1/machines/" + api::PercentEncode(machine_) + "/drive",
                             operation),
             200));
  DriveQueued q;
  if (!r.value("first_index", json()).is_number_unsigned() ||
      !r.value("end_index", json()).is_number_unsigned()) {
    return Status::DataError(fmt::format("fdmd's drive answer lacks its indices: {}", r.dump()));
  }
  q.first_index = r["first_index"].get<uint64_t>();
  q.end_index = r["end_index"].get<uint64_t>();
  q.message = Text(r, "message");
  q.last_error_before = before.last_error;
  return q;
}

Status DriveClient::Wait(const DriveQueued& queued, const WaitOptions& options,
                         std::string_view command) {
  InterruptScope interrupts;
  const auto start = Clock::now();
  auto next_note = start + options.first_note;
  uint64_t seen = 0;
  int stopped_polls = 0;
  const std::string still_queued = fmt::format(
      "the commands are still queued on {}; 'fdmctl drive {} stop' stops them", machine_, machine_);
  while (true) {
    FDM_ASSIGN_OR_RETURN(const MachineView m, Machine());
    const uint64_t exec = m.exec_next.value_or(0);
    if (m.exec_next && exec >= queued.end_index) return Status::Ok();
    if (m.link == "failed" || m.link == "refused") {
      return Status::Unavailable(
          fmt::format("the link to {} {} ({}) before it was done", machine_, m.link, m.last_error));
    }
    if (exec < seen) {
      return Status::Unavailable(fmt::format(
          "{}'s session restarted (its executed index went back from {} to {}: a power loss or "
          "a reset?) before it was done",
          machine_, seen, exec));
    }
    seen = exec;
    if (m.last_error != queued.last_error_before && m.last_error.rfind("machine fault", 0) == 0) {
      return Status::FailedPrecondition(
          fmt::format("{} reported {}; it holds its queue: 'fdmctl drive {} stop' clears it",
                      machine_, m.last_error, machine_));
    }
    // The runner's snapshot may lag the answer by one loop turn: two polls make it sure.
    stopped_polls =
        options.program && m.activity != "running a drive program" ? stopped_polls + 1 : 0;
    if (stopped_polls >= 2) {
      return Status::FailedPrecondition(
          fmt::format("{} stopped running the program at machine index {} of {} to {}{}", machine_,
                      exec, queued.first_index, queued.end_index,
                      m.last_error.empty() ? "" : fmt::format(" ({})", m.last_error)));
    }
    const auto now = Clock::now();
    if (now >= next_note) {
      next_note = now + options.note_every;
      const uint64_t total = queued.end_index - queued.first_index;
      const uint64_t done = exec > queued.first_index ? exec - queued.first_index : 0;
      fmt::print(stderr, "{}: {}: {}: {} of {} commands executed after {:.0f} s\n", command,
                 machine_, queued.message, done, total,
                 std::chrono::duration<double>(now - start).count());
    }
    for (auto slept = std::chrono::milliseconds(0); slept < options.poll;
         slept += std::chrono::milliseconds(20)) {
      if (g_interrupted.load()) {
        return Status::Cancelled(fmt::format("stopped waiting: {}", still_queued));
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
}

Result<DriveQueued> Perform(DriveClient& client, const json& operation, bool wait,
                            const WaitOptions& options, std::string_view command) {
  const auto start = Clock::now();
  FDM_ASSIGN_OR_RETURN(const DriveQueued q, client.Send(operation));
  if (q.end_index == q.first_index) {
    fmt::print("{}: {}\n", client.machine(), q.message);
  } else if (!wait) {
    fmt::print("{}: {}: queued as machine commands {} to {}\n", client.machine(), q.message,
               q.first_index, q.end_index - 1);
  } else {
    FDM_RETURN_IF_ERROR(client.Wait(q, options, command).WithContext(q.message));
    fmt::print("{}: {}: done in {:.1f} s\n", client.machine(), q.message,
               std::chrono::duration<double>(Clock::now() - start).count());
  }
  std::fflush(stdout);
  return q;
}

}  // namespace fdm::cli
