#include "fdm/systemd/watchdog.h"

#include <systemd/sd-daemon.h>

#include <cstdint>
#include <cstdlib>

#include <fmt/format.h>

namespace fdm::systemd {

Result<std::optional<WatchdogRequest>> RequestedWatchdog() {
  uint64_t usec = 0;
  const int r = sd_watchdog_enabled(/*unset_environment=*/0, &usec);
  if (r < 0) {
    // libsystemd refuses a value that is not a positive decimal number; name both variables.
    const char* timeout = std::getenv("WATCHDOG_USEC");
    const char* pid = std::getenv("WATCHDOG_PID");
    return Status::DataError(fmt::format(
        "the service manager's watchdog is malformed: WATCHDOG_USEC='{}' (microseconds, above 0), "
        "WATCHDOG_PID='{}' (a process id, or unset)",
        timeout ? timeout : "", pid ? pid : ""));
  }
  if (r == 0) return std::optional<WatchdogRequest>();
  const std::chrono::microseconds timeout(usec);
  return std::optional<WatchdogRequest>(WatchdogRequest{timeout, timeout / 2});
}

}  // namespace fdm::systemd
