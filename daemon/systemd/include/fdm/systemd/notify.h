// The service manager's notification protocol (sd_notify(3)), for fdmd run as a systemd service
// of Type=notify: readiness, reloading, stopping, a status line, watchdog pings and more time to
// stop. Each call sends one datagram of newline-separated assignments to the socket NOTIFY_SOCKET
// names (a path, or an abstract socket when it starts with '@'), through libsystemd. When
// NOTIFY_SOCKET is unset (fdmd not started by systemd) every call does nothing and returns Ok.
// The environment is read at each call and never changed.
//
// A status text is one assignment: a newline or NUL in it (which would end it and start another
// assignment) becomes a space, and it is cut to kMaxStatusBytes without splitting a UTF-8
// sequence.
//
// Failures are IoError naming NOTIFY_SOCKET's value and the system's reason. The daemon logs them
// and goes on: the manager sees a missing READY as a start timeout and a missing WATCHDOG as a
// hang, which is what they are.
//
// Thread-safety: thread-safe. Every call is a datagram of its own, so calls from several threads
// never mix, and each carries the process's id, so NotifyAccess=main accepts them from any thread
// of the main process.
#pragma once

#include <chrono>
#include <cstddef>
#include <string_view>

#include "fdm/common/status.h"

namespace fdm::systemd {

// The longest status text sent, in bytes.
inline constexpr size_t kMaxStatusBytes = 1024;

// True when NOTIFY_SOCKET is set: a service manager listens.
bool NotifyEnabled();

// READY=1: start-up, or a reload, is complete and the daemon serves. With a status text, STATUS=
// in the same datagram.
Status NotifyReady(std::string_view status = {});

// RELOADING=1 with MONOTONIC_USEC= (CLOCK_MONOTONIC now, in microseconds, which systemd 253 and
// later want for Type=notify-reload; older managers ignore it): the configuration is being read
// again. REQUIRES: NotifyReady once the reload is done, whether it succeeded or not.
Status NotifyReloading(std::string_view status = {});

// STOPPING=1: the daemon is shutting down (pausing builds at a safe point).
Status NotifyStopping(std::string_view status = {});

// STATUS=: a one-line description of what the daemon does, for systemctl status.
Status NotifyStatus(std::string_view status);

// WATCHDOG=1: the daemon is alive. Send it at least every WatchdogRequest::ping_interval
// (watchdog.h).
Status NotifyWatchdog();

// EXTEND_TIMEOUT_USEC=: the start, reload or stop under way needs up to `more` from now (a build
// that takes longer than TimeoutStopSec= to reach a safe point). REQUIRES: more > 0.
Status NotifyExtendTimeout(std::chrono::microseconds more);

}  // namespace fdm::systemd
