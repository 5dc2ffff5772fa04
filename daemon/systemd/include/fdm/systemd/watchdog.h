// The watchdog the service manager asked for (WatchdogSec= in the unit): systemd passes its
// timeout as WATCHDOG_USEC and the process it asks it of as WATCHDOG_PID (sd_watchdog_enabled(3)).
// A daemon that was asked sends NotifyWatchdog() (notify.h) at least every ping_interval, half
// the timeout, so one late ping does not get it killed.
//
// Thread-safety: thread-safe (reads the environment, changes nothing).
#pragma once

#include <chrono>
#include <optional>

#include "fdm/common/result.h"

namespace fdm::systemd {

struct WatchdogRequest {
  std::chrono::microseconds timeout;        // the manager restarts the service after this silence
  std::chrono::microseconds ping_interval;  // timeout / 2: send WATCHDOG=1 at least this often
};

// The watchdog asked of this process; none when WATCHDOG_USEC is unset or WATCHDOG_PID names
// another process (a child that inherited the environment). DataError naming the variable and
// its value when one is not a positive decimal number.
Result<std::optional<WatchdogRequest>> RequestedWatchdog();

}  // namespace fdm::systemd
