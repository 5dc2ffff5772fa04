#include "fdm/sim/control_socket.h"

#include <fcntl.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <fmt/format.h>

#include <cerrno>
#include <cstring>
#include <nlohmann/json.hpp>
#include <vector>

namespace fdm::sim {

namespace {

Status SysError(std::string_view what, const std::string& path) {
  return Status::IoError(fmt::format("--control {}: {}: {}", path, what, std::strerror(errno)));
}

// True when something answers on the socket at `path` (another simulator uses it).
bool SomeoneListens(const sockaddr_un& addr) {
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return false;
  const bool up = ::connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) == 0;
  ::close(fd);
  return up;
}

// Writes all of `s`; false when the peer is gone.
bool WriteAll(int fd, std::string_view s) {
  while (!s.empty()) {
    const ssize_t n = ::send(fd, s.data(), s.size(), MSG_NOSIGNAL);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    s.remove_prefix(static_cast<size_t>(n));
  }
  return true;
}

struct Client {
  int fd;
  std::string line;
  bool skipping = false;  // inside a line that was too long
};

}  // namespace

std::string ControlSocket::ErrorLine(std::string_view message) {
  nlohmann::json j;
  j["ok"] = false;
  j["error"] = std::string(message);
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

Result<std::unique_ptr<ControlSocket>> ControlSocket::Start(std::string path, Handler handler) {
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  if (path.empty() || path.size() >= sizeof addr.sun_path) {
    return Status::InvalidArgument(fmt::format("--control {}: a socket path has 1 to {} bytes",
                                               path, sizeof addr.sun_path - 1));
  }
  std::memcpy(addr.sun_path, path.data(), path.size());
  struct stat st {};
  if (::lstat(path.c_str(), &st) == 0) {
    if (!S_ISSOCK(st.st_mode)) {
      return Status::InvalidArgument(fmt::format(
          "--control {}: a file that is not a socket is in the way; it is left alone", path));
    }
    if (SomeoneListens(addr)) {
      return Status::Unavailable(fmt::format("--control {}: another program listens there", path));
    }
    ::unlink(path.c_str());  // stale, from a run that was killed
  }
  const int listener = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (listener < 0) return SysError("socket", path);
  if (::bind(listener, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0 ||
      ::listen(listener, 8) != 0) {
    Status s = SysError("bind", path);
    ::close(listener);
    return s;
  }
  int wake[2];
  if (::pipe2(wake, O_CLOEXEC | O_NONBLOCK) != 0) {
    Status s = SysError("pipe", path);
    ::close(listener);
    ::unlink(path.c_str());
    return s;
  }
  return std::unique_ptr<ControlSocket>(
      new ControlSocket(std::move(path), std::move(handler), listener, wake[0], wake[1]));
}

ControlSocket::ControlSocket(std::string path, Handler handler, int listener, int wake_read,
                             int wake_write)
    : path_(std::move(path)),
      handler_(std::move(handler)),
      listener_(listener),
      wake_read_(wake_read),
      wake_write_(wake_write) {
  thread_ = std::thread([this] { Run(); });
}

ControlSocket::~ControlSocket() { Stop(); }

void ControlSocket::Stop() {
  if (!thread_.joinable()) return;
  const char b = 1;
  (void)!::write(wake_write_, &b, 1);
  thread_.join();
  ::close(listener_);
  ::close(wake_read_);
  ::close(wake_write_);
  ::unlink(path_.c_str());
}

void ControlSocket::Run() {
  std::vector<Client> clients;
  std::vector<pollfd> fds;
  char buf[4096];
  for (;;) {
    fds.clear();
    fds.push_back({wake_read_, POLLIN, 0});
    fds.push_back({listener_, POLLIN, 0});
    for (const Client& c : clients) fds.push_back({c.fd, POLLIN, 0});
    if (::poll(fds.data(), fds.size(), -1) < 0) {
      if (errno == EINTR) continue;
      break;
    }
    if (fds[0].revents) break;
    if (fds[1].revents & POLLIN) {
      const int fd = ::accept4(listener_, nullptr, nullptr, SOCK_CLOEXEC);
      if (fd >= 0 && clients.size() >= kMaxClients) {
        WriteAll(fd,
                 ErrorLine(fmt::format("at most {} connections at a time", kMaxClients)) + "\n");
        ::close(fd);
      } else if (fd >= 0) {
        clients.push_back({fd, {}, false});
      }
    }
    // Clients, in the order polled (accepting above does not shift their slots).
    std::vector<bool> closed(clients.size(), false);
    for (size_t i = 0; i < clients.size() && i + 2 < fds.size(); ++i) {
      if (!fds[i + 2].revents) continue;
      Client& c = clients[i];
      const ssize_t n = ::read(c.fd, buf, sizeof buf);
      if (n <= 0) {
        if (n < 0 && errno == EINTR) continue;
        closed[i] = true;
        continue;
      }
      bool ok = true;
      for (ssize_t k = 0; k < n && ok; ++k) {
        const char ch = buf[k];
        if (ch == '\n') {
          std::string answer = c.skipping ? std::string() : handler_(c.line);
          if (!c.skipping) ok = WriteAll(c.fd, answer + "\n");
          c.line.clear();
          c.skipping = false;
        } else if (!c.skipping) {
          if (c.line.size() >= kMaxLineBytes) {
            ok = WriteAll(c.fd, ErrorLine(fmt::format("a request line has at most {} bytes; "
                                                      "this one is skipped",
                                                      kMaxLineBytes)) +
                                    "\n");
            c.line.clear();
            c.skipping = true;
          } else {
            c.line.push_back(ch);
          }
        }
      }
      if (!ok) closed[i] = true;
    }
    for (size_t i = closed.size(); i-- > 0;) {
      if (!closed[i]) continue;
      ::close(clients[i].fd);
      clients.erase(clients.begin() + static_cast<std::ptrdiff_t>(i));
    }
  }
  for (const Client& c : clients) ::close(c.fd);
}

}  // namespace fdm::sim
