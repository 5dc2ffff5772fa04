#include "job_text.h"

#include <fmt/format.h>

#include "daemon_client.h"
#include "start_time.h"

namespace fdm::cli {
namespace {

using nlohmann::json;

// " (REASON)" or "".
std::string InParens(const std::string& reason) {
  return reason.empty() ? "" : fmt::format(" ({})", reason);
}

// What a ready job waits for.
std::string ReadyWait(const json& job, const json* machine, int64_t now) {
  const std::string m = StringOf(job, "machine");
  const int64_t not_before = IntOf(job, "not_before_unix_ms", 0);
  if (not_before > now) {
    return fmt::format("waiting for its start time, {}", FormatClock(not_before, now));
  }
  if (machine == nullptr) return fmt::format("waiting for its machine {}", m);
  if (const int64_t holder = IntOf(*machine, "job", 0); holder != 0 && holder != IntOf(job, "id")) {
    return fmt::format("waiting for {}, which holds job {}", m, holder);
  }
  const std::string link = StringOf(*machine, "link");
  if (link != "connected") {
    const std::string error = StringOf(*machine, "last_error");
    return fmt::format("waiting for {}, whose link is {}{}", m, link.empty() ? "unknown" : link,
                       error.empty() ? "" : ": " + error);
  }
  const std::string activity = StringOf(*machine, "activity");
  if (StringOf(*machine, "plate_sensor") == "occupied" &&
      activity.find("plate") != std::string::npos) {
    return fmt::format(
        "waiting for the part on the plate of {} to be taken off (its plate sensor sees it)", m);
  }
  if (activity.find("plate") != std::string::npos) {
    return fmt::format("waiting for the plate of {} to be confirmed clear: fdmctl plate-clear {}",
                       m, m);
  }
  return fmt::format("waiting for {}{}", m, InParens(activity));
}

}  // namespace

bool IsEndState(std::string_view state) {
  return state == "done" || state == "failed" || state == "cancelled" || state == "interrupted" ||
         state == "deleted";
}

std::string LastReason(const json& job) {
  const json* events = MemberOf(job, "events");
  if (!events || !events->is_array() || events->empty()) return "";
  return StringOf(events->back(), "reason");
}

std::string JobSituation(const json& job, const json* machine, int64_t now) {
  const std::string state = StringOf(job, "state");
  const std::string m = StringOf(job, "machine");
  const int64_t id = IntOf(job, "id");
  const std::string reason = LastReason(job);
  if (state == "queued") return "queued, waiting to be sliced";
  if (state == "slicing") return "slicing";
  if (state == "ready") return "ready, " + ReadyWait(job, machine, now);
  if (state == "printing") {
    // The runner says "pausing" or "cancelling" until the machine has stopped.
    const std::string activity =
        machine && IntOf(*machine, "job", 0) == id ? StringOf(*machine, "activity") : "";
    return fmt::format("printing on {}{}", m,
                       activity.empty() || activity == "printing" ? "" : InParens(activity));
  }
  if (state == "paused") {
    return fmt::format("paused{}: fdmctl resume {} goes on", InParens(reason), id);
  }
  if (state == "interrupted") {
    return fmt::format(
        "interrupted{}: check {} and the part, then fdmctl resume {} rebuilds from the last "
        "completed z step (or fdmctl cancel {})",
        InParens(reason), m, id, id);
  }
  return fmt::format("{}{}", state, InParens(reason));
}

std::string EventLine(int64_t job, const json& event, int64_t now) {
  const std::string from = StringOf(event, "from");
  const std::string to = StringOf(event, "to");
  const std::string reason = StringOf(event, "reason");
  const std::string actor = StringOf(event, "actor");
  const std::string change = from.empty() ? "-> " + to : from + " -> " + to;
  return fmt::format("{}  job {}  {:<22} {}{}", FormatClock(IntOf(event, "at_unix_ms"), now), job,
                     change, reason, actor.empty() ? "" : fmt::format(" ({})", actor));
}

std::string EndLine(const json& job) {
  const int64_t id = IntOf(job, "id");
  const std::string state = StringOf(job, "state");
  const std::string reason = LastReason(job);
  if (state == "interrupted") return fmt::format("job {} {}", id, JobSituation(job, nullptr, 0));
  return fmt::format("job {} {}{}", id, state, reason.empty() ? "" : ": " + reason);
}

std::string MachineSummary(const json& machine) {
  const int64_t job = IntOf(machine, "job", 0);
  const std::string error = StringOf(machine, "last_error");
  const json* clear = MemberOf(machine, "plate_clear");
  const std::string sensor = StringOf(machine, "plate_sensor");
  return fmt::format("{}: link {}, {}{}, plate {}{}{}", StringOf(machine, "name"),
                     StringOf(machine, "link", "unknown"), StringOf(machine, "activity", "unknown"),
                     job ? fmt::format(" (job {})", job) : "",
                     clear && clear->is_boolean() && clear->get<bool>() ? "confirmed clear"
                                                                        : "not confirmed clear",
                     sensor.empty() || sensor == "unknown" ? "" : " (sensor: " + sensor + ")",
                     error.empty() ? "" : "; last error: " + error);
}

}  // namespace fdm::cli
