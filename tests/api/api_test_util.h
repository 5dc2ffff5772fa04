// What the API tests share: a real Server on a Unix socket in the test's temporary folder, run
// by threads of its own io_context, and raw socket helpers for the requests a well-behaved client
// would never send.
#pragma once

#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <future>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/io_context.hpp>

#include "fdm/api/server.h"
#include "temp_dir.h"

namespace fdm::api::testing {

// A started server with the threads that run its context. Stops and joins when destroyed.
class RunningServer {
 public:
  // The server for `router` on `options` (unix_socket.path must be set), its context run by
  // `threads` threads; the Start error otherwise.
  static Result<std::unique_ptr<RunningServer>> Start(Router router, ServerOptions options,
                                                      int threads = 1) {
    auto running = std::unique_ptr<RunningServer>(new RunningServer());
    Result<std::unique_ptr<Server>> server =
        Server::Start(running->io_, std::move(router), std::move(options));
    if (!server) return server.error();
    running->server_ = std::move(*server);
    for (int i = 0; i < threads; ++i)
      running->threads_.emplace_back([r = running.get()] { r->io_.run(); });
    return running;
  }

  ~RunningServer() {
    StopAndWait(std::chrono::milliseconds(0));
    work_.reset();
    io_.stop();
    for (auto& t : threads_) t.join();
  }

  // Stop(grace) and waits up to `wait` for its callback; false when it did not come.
  bool StopAndWait(std::chrono::milliseconds grace,
                   std::chrono::milliseconds wait = std::chrono::seconds(10)) {
    if (!stopped_) {
      auto done = std::make_shared<std::promise<void>>();
      stopped_ = done->get_future().share();
      server_->Stop(grace, [done] { done->set_value(); });
    }
    return stopped_->wait_for(wait) == std::future_status::ready;
  }

  Server& server() { return *server_; }
  boost::asio::io_context& io() { return io_; }

 private:
  RunningServer() : work_(boost::asio::make_work_guard(io_)) {}

  boost::asio::io_context io_;
  std::optional<boost::asio::executor_work_guard<boost::asio::io_context::executor_type>> work_;
  std::unique_ptr<Server> server_;
  std::vector<std::thread> threads_;
  std::optional<std::shared_future<void>> stopped_;
};

// A connected Unix stream socket to `path`, or -1 (the test failed).
inline int RawConnect(const std::string& path) {
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::memcpy(addr.sun_path, path.data(), std::min(path.size(), sizeof(addr.sun_path) - 1));
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)) != 0) {
    ADD_FAILURE() << "connect " << path << ": " << std::strerror(errno);
    ::close(fd);
    return -1;
  }
  return fd;
}

inline bool SendAll(int fd, std::string_view bytes) {
  while (!bytes.empty()) {
    const ssize_t n = ::send(fd, bytes.data(), bytes.size(), MSG_NOSIGNAL);
    if (n <= 0) return false;
    bytes.remove_prefix(static_cast<size_t>(n));
  }
  return true;
}

// What `fd` gives until the peer closes, `until` appears, or `timeout` passes.
inline std::string ReadFor(int fd, std::chrono::milliseconds timeout, std::string_view until = {}) {
  std::string out;
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (true) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) break;
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(left.count())) <= 0) break;
    char buf[4096];
    const ssize_t n = ::recv(fd, buf, sizeof(buf), 0);
    if (n <= 0) break;
    out.append(buf, static_cast<size_t>(n));
    if (!until.empty() && out.find(until) != std::string::npos) break;
  }
  return out;
}

// Connects to `path`, sends `request` and returns what comes back as ReadFor does ("" and a
// failed test when it cannot connect or send).
inline std::string Exchange(const std::string& path, std::string_view request,
                            std::chrono::milliseconds timeout = std::chrono::seconds(5),
                            std::string_view until = {}) {
  const int fd = RawConnect(path);
  if (fd < 0) return "";
  std::string answer;
  if (SendAll(fd, request)) {
    answer = ReadFor(fd, timeout, until);
  } else {
    ADD_FAILURE() << "cannot send to " << path;
  }
  ::close(fd);
  return answer;
}

}  // namespace fdm::api::testing
