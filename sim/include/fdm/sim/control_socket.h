// ControlSocket: a Unix stream socket on which a test or an operator steers a running
// simulator: one request per line, each answered by one line (docs/SIMULATOR.md, "Serving a
// link", lists the requests). Lines are bounded: a line longer than kMaxLineBytes is answered
// with an error and skipped up to its newline; at most kMaxClients connections at a time (one
// more is told so and closed). The socket file is removed by Stop() and the destructor; a stale
// socket left by a killed run is replaced, any other file at the path is refused.
//
// Thread-safety: the handler runs on the socket's own thread, one request at a time; Stop() may
// be called from any other thread.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <thread>

#include "fdm/common/result.h"

namespace fdm::sim {

class ControlSocket {
 public:
  static constexpr size_t kMaxLineBytes = 64 * 1024;
  static constexpr size_t kMaxClients = 16;
  // Returns the answer to one request line (without its newline), as one line.
  using Handler = std::function<std::string(std::string_view line)>;
  // The answer to a line that is too long (also used by the handler's callers for bad lines).
  static std::string ErrorLine(std::string_view message);

  // InvalidArgument for a path that is too long or has a file other than a socket in the way;
  // IoError when the socket cannot be made.
  static Result<std::unique_ptr<ControlSocket>> Start(std::string path, Handler handler);
  ~ControlSocket();
  ControlSocket(const ControlSocket&) = delete;
  ControlSocket& operator=(const ControlSocket&) = delete;

  void Stop();  // idempotent
  const std::string& path() const { return path_; }

 private:
  ControlSocket(std::string path, Handler handler, int listener, int wake_read, int wake_write);
  void Run();

  const std::string path_;
  const Handler handler_;
  int listener_, wake_read_, wake_write_;
  std::thread thread_;
};

}  // namespace fdm::sim
