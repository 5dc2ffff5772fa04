// Server: the API's HTTP/1.1 transport (Boost.Beast) on a Unix socket and, optionally, on TCP
// loopback. It reads requests within the limits below, answers the ones the limits or the
// authorisation refuse itself, and hands the rest to the Router; it keeps connections alive
// between requests and streams server-sent events for handlers that return an event stream.
//
// The Unix socket is the access control: it is created with the caller's mode and group (bound,
// then chmod and chown, and only then listening, so nobody connects before the mode is set). An
// existing socket file is replaced only when nothing listens on it (a stale one left by a crash);
// a live one is refused (Unavailable), and so is any other file at that path. Stop removes the
// socket file if it is still the one this server made. On TCP only loopback addresses
// (127.0.0.0/8, ::1) are accepted, and every request must carry "Authorization: Bearer TOKEN"
// (compared in constant time) or gets 401 "unauthorized".
//
// Thread model: the server runs on the caller's io_context and never starts a thread. Every
// connection is serialised on a strand of its own, so handlers of one connection never overlap;
// when several threads run the context, handlers of different connections may run at once.
// Handlers run on the context's threads and must return quickly (hand long work to workers and
// answer 202), since a thread in a handler serves nothing else. Start, Stop, stats and tcp_port
// may be called from any thread.
//
// Lifetime: REQUIRES: the server is destroyed before its io_context. Destroying it stops it at
// once (in-flight requests are cut); Stop with a grace period lets them finish first.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "fdm/api/router.h"
#include "fdm/common/result.h"

namespace boost::asio {
class io_context;
}  // namespace boost::asio

namespace fdm::api {

struct UnixSocketOptions {
  std::string path;  // REQUIRES: at most 107 bytes (the kernel's sun_path)
  mode_t mode = 0660;
  std::optional<gid_t> group;  // the socket's group; none: the process's
};

struct TcpOptions {
  std::string address = "127.0.0.1";  // a loopback address; anything else is refused
  uint16_t port = 0;                  // 0: any free port (tcp_port() tells which)
  std::string token;                  // the bearer token; at least 16 bytes
};

struct ServerLimits {
  size_t max_header_bytes = 16 * 1024;       // request line and headers (431 beyond)
  size_t max_body_bytes = 64 * 1024 * 1024;  // request body (413 beyond, before it is read)
  size_t max_connections = 64;               // more get 503 "too_many_connections"
  std::chrono::milliseconds request_timeout{10'000};     // first byte to whole body, and a write
  std::chrono::milliseconds idle_timeout{60'000};        // keep-alive wait for the next request
  std::chrono::milliseconds heartbeat_interval{15'000};  // SSE comment when no event was sent
};

struct ServerOptions {
  UnixSocketOptions unix_socket;
  std::optional<TcpOptions> tcp;
  ServerLimits limits;
  LogFn log;  // transport faults and handler exceptions
};

// Counters since Start (a snapshot).
struct ServerStats {
  uint64_t connections_accepted = 0;
  uint64_t connections_refused = 0;  // over max_connections
  uint64_t connections_open = 0;
  uint64_t requests = 0;         // requests answered (errors included)
  uint64_t streams_open = 0;     // event-stream clients connected now
  uint64_t streams_dropped = 0;  // clients dropped for falling behind
};

class Server {
 public:
  // Binds the Unix socket (and TCP, if asked) and starts accepting on `io`. Unavailable when a
  // server listens on the path already, FailedPrecondition when the path is some other file,
  // InvalidArgument for a path too long, a non-loopback address or a short token, IoError for
  // what the system refused (naming the path and the call).
  static Result<std::unique_ptr<Server>> Start(boost::asio::io_context& io, Router router,
                                               ServerOptions options);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  // Stops accepting and removes the socket file now, closes idle connections and event streams,
  // lets requests in flight finish (their responses say "Connection: close") for up to `grace`,
  // then closes what is left. `on_stopped` runs on the io_context once every connection is
  // closed. Later calls do nothing: only the first call's callback runs.
  void Stop(std::chrono::milliseconds grace, std::function<void()> on_stopped = {});

  ServerStats stats() const;
  uint16_t tcp_port() const;  // 0 without TCP
  const std::string& socket_path() const;

  struct Impl;  // the Asio state, shared with the connections; defined in server.cc only

 private:
  explicit Server(std::shared_ptr<Impl> impl);
  std::shared_ptr<Impl> impl_;
};

}  // namespace fdm::api
