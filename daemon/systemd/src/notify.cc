#include "fdm/systemd/notify.h"

#include <systemd/sd-daemon.h>
#include <time.h>

#include <cstdint>
#include <cstdlib>
#include <iterator>
#include <string>
#include <system_error>

#include <fmt/format.h>

namespace fdm::systemd {
namespace {

// True for a byte that continues a UTF-8 sequence (10xxxxxx).
bool IsContinuation(char c) { return (static_cast<unsigned char>(c) & 0xC0) == 0x80; }

// "STATUS=text" as one assignment: newlines and NULs become spaces, cut to kMaxStatusBytes on a
// UTF-8 boundary.
void AppendStatus(std::string& message, std::string_view status) {
  if (status.size() > kMaxStatusBytes) {
    size_t cut = kMaxStatusBytes;
    while (cut > 0 && IsContinuation(status[cut])) --cut;
    status = status.substr(0, cut);
  }
  if (!message.empty()) message += '\n';
  message += "STATUS=";
  for (char c : status) message += (c == '\n' || c == '\0') ? ' ' : c;
}

Status Send(const std::string& message) {
  const int r = sd_notify(/*unset_environment=*/0, message.c_str());
  if (r >= 0) return Status::Ok();  // 0: NOTIFY_SOCKET is unset, nobody to tell
  const char* socket = std::getenv("NOTIFY_SOCKET");
  return Status::IoError(fmt::format("cannot notify the service manager at NOTIFY_SOCKET={}: {}",
                                     socket ? socket : "", std::system_category().message(-r)));
}

// `assignment`, then STATUS= when a status is given.
Status SendWithStatus(std::string assignment, std::string_view status) {
  if (!status.empty()) AppendStatus(assignment, status);
  return Send(assignment);
}

}  // namespace

bool NotifyEnabled() {
  const char* socket = std::getenv("NOTIFY_SOCKET");
  return socket != nullptr && *socket != '\0';
}

Status NotifyReady(std::string_view status) { return SendWithStatus("READY=1", status); }

Status NotifyReloading(std::string_view status) {
  timespec now{};
  clock_gettime(CLOCK_MONOTONIC, &now);
  const uint64_t usec =
      static_cast<uint64_t>(now.tv_sec) * 1'000'000 + static_cast<uint64_t>(now.tv_nsec) / 1'000;
  return SendWithStatus(fmt::format("RELOADING=1\nMONOTONIC_USEC={}", usec), status);
}

Status NotifyStopping(std::string_view status) { return SendWithStatus("STOPPING=1", status); }

Status NotifyStatus(std::string_view status) {
  std::string message;
  AppendStatus(message, status);
  return Send(message);
}

Status NotifyWatchdog() { return Send("WATCHDOG=1"); }

Status NotifyExtendTimeout(std::chrono::microseconds more) {
  return Send(fmt::format("EXTEND_TIMEOUT_USEC={}", more.count()));
}

}  // namespace fdm::systemd
