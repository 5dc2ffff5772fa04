#include "fdm/api/server.h"

#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <string_view>
#include <utility>
#include <vector>

#include <boost/asio/bind_executor.hpp>
#include <boost/asio/dispatch.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/local/stream_protocol.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/strand.hpp>
#include <boost/asio/write.hpp>
#include <boost/beast/core/flat_buffer.hpp>
#include <boost/beast/http/error.hpp>
#include <boost/beast/http/parser.hpp>
#include <boost/beast/http/read.hpp>
#include <boost/beast/http/write.hpp>

#include <fmt/format.h>

#include "fdm/api/event_topic.h"
#include "fdm/common/thread_annotations.h"
#include "http_message.h"

namespace fdm::api {
namespace {

namespace net = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
using Local = net::local::stream_protocol;
using Tcp = net::ip::tcp;
using Strand = net::strand<net::io_context::executor_type>;
using error_code = boost::system::error_code;

constexpr size_t kMaxSocketPath = sizeof(sockaddr_un{}.sun_path) - 1;
constexpr size_t kMinTokenBytes = 16;
// What a connection that is closed after an error may still send before it is cut (the client's
// unread upload), so that it reads the error instead of a reset.
constexpr size_t kLingerBytes = 1024 * 1024;
constexpr std::chrono::milliseconds kLingerTime{1000};
constexpr std::chrono::milliseconds kAcceptRetry{100};
constexpr std::string_view kStreamHeader =
    "HTTP/1.1 200 OK\r\nContent-Type: text/event-stream\r\nCache-Control: no-cache\r\n"
    "Connection: close\r\n\r\n: stream open\n\n";
constexpr std::string_view kHeartbeat = ": heartbeat\n\n";
constexpr std::string_view kContinue = "HTTP/1.1 100 Continue\r\n\r\n";

std::string Errno(int e) { return std::strerror(e); }

// One connection, whatever its socket. Stop requests come from the server's strand.
class Connection {
 public:
  virtual ~Connection() = default;
  virtual void RequestStop() = 0;  // finish the request in flight, then close
  virtual void ForceClose() = 0;
};

}  // namespace

struct Server::Impl : std::enable_shared_from_this<Server::Impl> {
  Impl(net::io_context& context, Router r, ServerOptions o)
      : io(context),
        strand(net::make_strand(context)),
        router(std::move(r)),
        options(std::move(o)),
        grace_timer(strand) {}

  Status OpenUnix();
  Status OpenTcp();
  // Accepts connections on `acceptor` until it is closed.
  template <typename Acceptor>
  void Accept(Acceptor& acceptor, bool tcp);
  template <typename Socket>
  void OnAccept(const error_code& ec, Socket socket, bool tcp);
  void Stop(std::chrono::milliseconds grace, std::function<void()> on_stopped);
  void RemoveSocketFile() EXCLUDES(mu);
  void ForceCloseAll() EXCLUDES(mu);  // closes every connection now, requests in flight too
  void ConnectionClosed() EXCLUDES(mu);
  void CheckStopped() EXCLUDES(mu);
  bool stopping() const { return stopping_flag.load(); }

  net::io_context& io;
  Strand strand;  // acceptors, the grace timer
  const Router router;
  const ServerOptions options;
  std::optional<Local::acceptor> unix_acceptor;
  std::optional<Tcp::acceptor> tcp_acceptor;
  net::steady_timer grace_timer;
  uint16_t port = 0;
  std::atomic<bool> stopping_flag{false};

  std::atomic<uint64_t> accepted{0}, refused{0}, open{0}, requests{0}, streams{0}, dropped{0};

  Mutex mu;
  std::vector<std::weak_ptr<Connection>> connections GUARDED_BY(mu);
  size_t live GUARDED_BY(mu) = 0;  // connections not yet destroyed, refused ones too
  bool stop_begun GUARDED_BY(mu) = false;
  bool stopped_reported GUARDED_BY(mu) = false;
  std::function<void()> on_stopped GUARDED_BY(mu);
  bool socket_file_ours GUARDED_BY(mu) = false;
  dev_t socket_dev GUARDED_BY(mu) = 0;
  ino_t socket_ino GUARDED_BY(mu) = 0;
};

namespace {

using Impl = Server::Impl;

template <typename Socket>
class Session final : public Connection, public std::enable_shared_from_this<Session<Socket>> {
 public:
  Session(std::shared_ptr<Impl> server, Socket socket, bool tcp, bool refuse)
      : server_(std::move(server)),
        socket_(std::move(socket)),
        timer_(socket_.get_executor()),
        heartbeat_(socket_.get_executor()),
        tcp_(tcp),
        refuse_(refuse) {
    if (!refuse_) server_->open++;
  }
  ~Session() override {
    if (!refuse_) server_->open--;
    if (streaming_) server_->streams--;
    server_->ConnectionClosed();
  }

  void Begin() {
    net::dispatch(socket_.get_executor(), [self = this->shared_from_this()] {
      if (self->refuse_) {
        self->Send(Response::Error(503, "too_many_connections",
                                   fmt::format("the server has {} connections open already",
                                               self->server_->options.limits.max_connections)),
                   false);
      } else {
        self->WaitForRequest();
      }
    });
  }

  void RequestStop() override {
    net::post(socket_.get_executor(), [self = this->shared_from_this()] {
      self->stop_requested_ = true;
      if (self->phase_ == Phase::kIdle || self->phase_ == Phase::kStreaming) self->Close();
    });
  }
  void ForceClose() override {
    net::post(socket_.get_executor(), [self = this->shared_from_this()] { self->Close(); });
  }

 private:
  enum class Phase { kIdle, kBusy, kStreaming, kClosing };

  const ServerLimits& limits() const { return server_->options.limits; }

  // Closes the connection when `timeout` passes before the next Arm or Close.
  void Arm(std::chrono::milliseconds timeout) {
    const uint64_t generation = ++timer_generation_;
    timer_.expires_after(timeout);
    timer_.async_wait([weak = this->weak_from_this(), generation](const error_code& ec) {
      auto self = weak.lock();
      if (ec || !self || self->timer_generation_ != generation) return;
      self->Close();
    });
  }

  void WaitForRequest() {
    if (stop_requested_ || closed_) return Close();
    phase_ = Phase::kIdle;
    parser_.emplace();
    parser_->header_limit(static_cast<uint32_t>(limits().max_header_bytes));
    parser_->body_limit(limits().max_body_bytes);
    if (buffer_.size() > 0) return ReadHeader();  // a pipelined request is here already
    Arm(limits().idle_timeout);
    socket_.async_wait(Socket::wait_read, [self = this->shared_from_this()](const error_code& ec) {
      if (ec) return self->Close();
      self->ReadHeader();
    });
  }

  void ReadHeader() {
    phase_ = Phase::kBusy;
    Arm(limits().request_timeout);
    http::async_read_header(
        socket_, buffer_, *parser_,
        [self = this->shared_from_this()](const error_code& ec, size_t) { self->OnHeader(ec); });
  }

  // True when `ec` ended the request; then the connection is answered or closed.
  bool Failed(const error_code& ec) {
    if (!ec) return false;
    if (ec.category() == error_code(http::error::end_of_stream).category() &&
        ec != http::error::end_of_stream && ec != http::error::partial_message) {
      server_->requests++;
      // The size the request announced: its header's fields are in once the parser found the
      // body over the limit from them.
      std::optional<uint64_t> length;
      if (parser_ && ec == http::error::body_limit) {
        const auto field = parser_->get()[http::field::content_length];
        uint64_t n = 0;
        const auto [end, err] = std::from_chars(field.data(), field.data() + field.size(), n);
        if (!field.empty() && err == std::errc() && end == field.data() + field.size()) length = n;
      }
      Send(internal::ForParseError(ec, limits().max_header_bytes, limits().max_body_bytes, length),
           false);
    } else {
      Close();
    }
    return true;
  }

  void OnHeader(const error_code& ec) {
    if (Failed(ec)) return;
    const auto& header = parser_->get();
    const auto authorization = header[http::field::authorization];
    if (tcp_ &&
        !internal::BearerMatches(std::string_view(authorization.data(), authorization.size()),
                                 server_->options.tcp->token)) {
      server_->requests++;
      Response r = Response::Error(401, "unauthorized",
                                   "this TCP endpoint needs the header 'Authorization: Bearer "
                                   "TOKEN' with the daemon's token");
      r.headers.emplace_back("WWW-Authenticate", "Bearer");
      return Send(r, false);
    }
    if (beast::iequals(header[http::field::expect], "100-continue") && !parser_->is_done()) {
      return net::async_write(socket_, net::buffer(kContinue.data(), kContinue.size()),
                              [self = this->shared_from_this()](const error_code& e, size_t) {
                                if (e) return self->Close();
                                self->ReadBody();
                              });
    }
    ReadBody();
  }

  void ReadBody() {
    http::async_read(
        socket_, buffer_, *parser_,
        [self = this->shared_from_this()](const error_code& ec, size_t) { self->OnBody(ec); });
  }

  void OnBody(const error_code& ec) {
    if (Failed(ec)) return;
    server_->requests++;
    const bool keep_alive = parser_->get().keep_alive();
    Request request = internal::FromBeast(parser_->release());
    Response response = server_->router.Dispatch(request, server_->options.log);
    if (response.events) return Stream(std::move(response.events));
    Send(response, keep_alive && !stop_requested_ && !server_->stopping());
  }

  void Send(const Response& response, bool keep_alive) {
    phase_ = Phase::kBusy;
    response_ = internal::ToBeast(response, keep_alive);
    Arm(limits().request_timeout);
    http::async_write(socket_, response_,
                      [self = this->shared_from_this(), keep_alive](const error_code& ec, size_t) {
                        if (ec) return self->Close();
                        if (keep_alive) return self->WaitForRequest();
                        self->Linger();
                      });
  }

  // Ends the connection after a last response: no more sending, and what the client still sends
  // (up to kLingerBytes, for kLingerTime) is read and dropped, so the response is not lost to a
  // reset.
  void Linger() {
    phase_ = Phase::kClosing;
    error_code ignored;
    socket_.shutdown(Socket::shutdown_send, ignored);
    Arm(kLingerTime);
    Drain();
  }
  void Drain() {
    socket_.async_read_some(net::buffer(scratch_),
                            [self = this->shared_from_this()](const error_code& ec, size_t n) {
                              self->lingered_ += n;
                              if (ec || self->lingered_ > kLingerBytes) return self->Close();
                              self->Drain();
                            });
  }

  // Event streams: the header, then the topic's events as they come, heartbeats between them.
  void Stream(std::shared_ptr<EventTopic> topic) {
    phase_ = Phase::kStreaming;
    streaming_ = true;
    server_->streams++;
    if (stop_requested_ || server_->stopping()) return Close();
    subscription_ = topic->Subscribe([weak = this->weak_from_this()] {
      if (auto self = weak.lock()) self->Wake();
    });
    pending_.assign(kStreamHeader);
    Pump();
    Heartbeat();
    WatchForHangUp();
  }

  // Called on publishing threads; posts one Pump however many events come before it runs.
  void Wake() {
    if (wake_posted_.exchange(true)) return;
    net::post(socket_.get_executor(), [self = this->shared_from_this()] {
      self->wake_posted_ = false;
      self->Pump();
    });
  }

  void Pump() {
    if (closed_) return;
    // Checked before a write in progress: a client that stopped reading holds its write forever.
    if (subscription_->overflowed()) {
      server_->dropped++;
      Log(server_->options.log, "dropped an event-stream client that fell behind");
      return Close();
    }
    if (writing_) return;
    for (const Event& e : subscription_->Take()) pending_ += FormatSseEvent(e);
    if (pending_.empty()) return;
    writing_ = true;
    writing_buffer_.swap(pending_);
    pending_.clear();
    Arm(limits().request_timeout);  // a client that reads nothing for this long is dropped
    net::async_write(socket_, net::buffer(writing_buffer_),
                     [self = this->shared_from_this()](const error_code& ec, size_t) {
                       self->writing_ = false;
                       self->writing_buffer_.clear();
                       if (ec) return self->Close();
                       ++self->timer_generation_;  // the write came through: no deadline now
                       self->timer_.cancel();
                       self->Pump();
                     });
  }

  void Heartbeat() {
    heartbeat_.expires_after(limits().heartbeat_interval);
    heartbeat_.async_wait([weak = this->weak_from_this()](const error_code& ec) {
      auto self = weak.lock();
      if (ec || !self || self->closed_) return;
      if (!self->writing_ && self->pending_.empty()) self->pending_.assign(kHeartbeat);
      self->Pump();
      self->Heartbeat();
    });
  }

  // A stream's client sends nothing; a read that completes means it left (or misbehaves).
  void WatchForHangUp() {
    socket_.async_read_some(net::buffer(scratch_),
                            [self = this->shared_from_this()](const error_code& ec, size_t) {
                              if (ec) return self->Close();
                              self->WatchForHangUp();
                            });
  }

  void Close() {
    if (closed_) return;
    closed_ = true;
    phase_ = Phase::kClosing;
    ++timer_generation_;
    timer_.cancel();
    heartbeat_.cancel();
    subscription_.reset();
    error_code ignored;
    socket_.shutdown(Socket::shutdown_both, ignored);
    socket_.close(ignored);
  }

  std::shared_ptr<Impl> server_;
  Socket socket_;
  net::steady_timer timer_;
  net::steady_timer heartbeat_;
  const bool tcp_;
  const bool refuse_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
  internal::BeastResponse response_;
  std::array<char, 4096> scratch_{};
  size_t lingered_ = 0;
  uint64_t timer_generation_ = 0;
  Phase phase_ = Phase::kIdle;
  bool stop_requested_ = false;
  bool closed_ = false;
  bool streaming_ = false;
  bool writing_ = false;
  std::atomic<bool> wake_posted_{false};
  std::shared_ptr<EventTopic::Subscription> subscription_;
  std::string pending_;
  std::string writing_buffer_;
};

// Whether a server answers at the Unix socket `path`: Ok with false for a stale socket (nothing
// listens), true for a live one, an error when it cannot be told.
Result<bool> SomethingListens(const std::string& path) {
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return Status::IoError(fmt::format("socket(AF_UNIX): {}", Errno(errno)));
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::memcpy(addr.sun_path, path.data(), path.size());
  const int rc = ::connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr));
  const int e = errno;
  ::close(fd);
  if (rc == 0 || e == EAGAIN) return true;  // EAGAIN: its backlog is full, it is alive
  if (e == ECONNREFUSED) return false;
  return Status::IoError(
      fmt::format("cannot tell whether a server listens on {}: connect: {}", path, Errno(e)));
}

}  // namespace

Status Impl::OpenUnix() {
  const UnixSocketOptions& u = options.unix_socket;
  if (u.path.empty()) return Status::InvalidArgument("the API socket path is empty");
  if (u.path.size() > kMaxSocketPath) {
    return Status::InvalidArgument(
        fmt::format("the API socket path {} is {} bytes long; a Unix socket path has at most {}",
                    u.path, u.path.size(), kMaxSocketPath));
  }
  struct stat st {};
  if (::lstat(u.path.c_str(), &st) == 0) {
    if (!S_ISSOCK(st.st_mode)) {
      return Status::FailedPrecondition(fmt::format(
          "{} exists and is not a socket; it is left as it is (remove it or choose another path)",
          u.path));
    }
    FDM_ASSIGN_OR_RETURN(const bool listening, SomethingListens(u.path));
    if (listening) {
      return Status::Unavailable(
          fmt::format("a server listens on {} already (is fdmd running?)", u.path));
    }
    if (::unlink(u.path.c_str()) != 0 && errno != ENOENT) {
      return Status::IoError(
          fmt::format("cannot remove the stale socket {}: {}", u.path, Errno(errno)));
    }
    Log(options.log, fmt::format("replaced the stale socket {}", u.path));
  } else if (errno != ENOENT) {
    return Status::IoError(fmt::format("cannot look at {}: {}", u.path, Errno(errno)));
  }

  error_code ec;
  unix_acceptor.emplace(strand);
  unix_acceptor->open(Local(), ec);
  if (!ec) unix_acceptor->bind(Local::endpoint(u.path), ec);
  if (ec)
    return Status::IoError(fmt::format("cannot bind the socket {}: {}", u.path, ec.message()));
  // Not listening yet: nobody can connect before the mode and group are set.
  auto fail = [&](std::string what) {
    ::unlink(u.path.c_str());
    return Status::IoError(std::move(what));
  };
  if (::chmod(u.path.c_str(), u.mode) != 0) {
    return fail(fmt::format("cannot set mode {:04o} on {}: {}", u.mode, u.path, Errno(errno)));
  }
  if (u.group && ::chown(u.path.c_str(), static_cast<uid_t>(-1), *u.group) != 0) {
    return fail(fmt::format("cannot give {} the group {}: {}", u.path, *u.group, Errno(errno)));
  }
  if (::lstat(u.path.c_str(), &st) != 0) {
    return fail(fmt::format("cannot look at {}: {}", u.path, Errno(errno)));
  }
  unix_acceptor->listen(net::socket_base::max_listen_connections, ec);
  if (ec) return fail(fmt::format("cannot listen on {}: {}", u.path, ec.message()));
  MutexLock lock(mu);
  socket_file_ours = true;
  socket_dev = st.st_dev;
  socket_ino = st.st_ino;
  return Status::Ok();
}

Status Impl::OpenTcp() {
  const TcpOptions& t = *options.tcp;
  error_code ec;
  const net::ip::address address = net::ip::make_address(t.address, ec);
  if (ec) return Status::InvalidArgument(fmt::format("'{}' is not an IP address", t.address));
  if (!address.is_loopback()) {
    return Status::InvalidArgument(fmt::format(
        "refusing to serve the API on {}: TCP is for loopback only (127.0.0.1 or ::1); use the "
        "Unix socket with its group for other users",
        t.address));
  }
  if (t.token.size() < kMinTokenBytes) {
    return Status::InvalidArgument(
        fmt::format("the API token has {} bytes; TCP needs a token of at least {}", t.token.size(),
                    kMinTokenBytes));
  }
  tcp_acceptor.emplace(strand);
  const Tcp::endpoint endpoint(address, t.port);
  tcp_acceptor->open(endpoint.protocol(), ec);
  if (!ec) tcp_acceptor->set_option(net::socket_base::reuse_address(true), ec);
  if (!ec) tcp_acceptor->bind(endpoint, ec);
  if (!ec) tcp_acceptor->listen(net::socket_base::max_listen_connections, ec);
  if (ec) {
    return Status::IoError(
        fmt::format("cannot listen on {} port {}: {}", t.address, t.port, ec.message()));
  }
  port = tcp_acceptor->local_endpoint().port();
  return Status::Ok();
}

template <typename Acceptor>
void Impl::Accept(Acceptor& acceptor, bool tcp) {
  acceptor.async_accept(net::make_strand(io), [self = shared_from_this(), &acceptor, tcp](
                                                  const error_code& ec, auto socket) {
    self->OnAccept(ec, std::move(socket), tcp);
    if (self->stopping() || !acceptor.is_open()) return;
    if (!ec) return self->Accept(acceptor, tcp);
    // Out of descriptors or memory: try again shortly rather than spin.
    auto retry = std::make_shared<net::steady_timer>(self->strand, kAcceptRetry);
    retry->async_wait([self, retry, &acceptor, tcp](const error_code& e) {
      if (!e && !self->stopping() && acceptor.is_open()) self->Accept(acceptor, tcp);
    });
  });
}

template <typename Socket>
void Impl::OnAccept(const error_code& ec, Socket socket, bool tcp) {
  if (ec) {
    if (ec != net::error::operation_aborted) Log(options.log, "accept: " + ec.message());
    return;
  }
  if (stopping()) return;
  accepted++;
  const bool refuse = open.load() >= options.limits.max_connections;
  if (refuse) refused++;
  auto session =
      std::make_shared<Session<Socket>>(shared_from_this(), std::move(socket), tcp, refuse);
  {
    MutexLock lock(mu);
    ++live;
    std::erase_if(connections, [](const std::weak_ptr<Connection>& w) { return w.expired(); });
    connections.push_back(session);
  }
  session->Begin();
}

void Impl::RemoveSocketFile() {
  MutexLock lock(mu);
  if (!socket_file_ours) return;
  socket_file_ours = false;
  const std::string& path = options.unix_socket.path;
  struct stat st {};
  // Only the file this server made: a later server's socket at the same path stays.
  if (::lstat(path.c_str(), &st) == 0 && st.st_dev == socket_dev && st.st_ino == socket_ino) {
    ::unlink(path.c_str());
  }
}

void Impl::Stop(std::chrono::milliseconds grace, std::function<void()> callback) {
  stopping_flag = true;
  RemoveSocketFile();
  net::post(strand, [self = shared_from_this(), grace, callback = std::move(callback)]() mutable {
    std::vector<std::shared_ptr<Connection>> now;
    {
      MutexLock lock(self->mu);
      if (self->stop_begun) return;
      self->stop_begun = true;
      self->on_stopped = std::move(callback);
      for (const auto& w : self->connections) {
        if (auto c = w.lock()) now.push_back(std::move(c));
      }
    }
    error_code ignored;
    if (self->unix_acceptor) self->unix_acceptor->close(ignored);
    if (self->tcp_acceptor) self->tcp_acceptor->close(ignored);
    for (const auto& c : now) c->RequestStop();
    self->grace_timer.expires_after(grace);
    self->grace_timer.async_wait([weak = self->weak_from_this()](const error_code& ec) {
      if (auto s = weak.lock(); s && !ec) s->ForceCloseAll();
    });
    self->CheckStopped();
  });
}

void Impl::ForceCloseAll() {
  std::vector<std::shared_ptr<Connection>> left;
  {
    MutexLock lock(mu);
    for (const auto& w : connections) {
      if (auto c = w.lock()) left.push_back(std::move(c));
    }
  }
  for (const auto& c : left) c->ForceClose();
}

void Impl::ConnectionClosed() {
  {
    MutexLock lock(mu);
    --live;
  }
  CheckStopped();
}

void Impl::CheckStopped() {
  std::function<void()> callback;
  {
    MutexLock lock(mu);
    if (!stop_begun || stopped_reported || live > 0) return;
    stopped_reported = true;
    callback = std::move(on_stopped);
  }
  // The grace timer is the strand's; cancelled there, so that the context has no work left.
  net::post(strand, [self = shared_from_this()] { self->grace_timer.cancel(); });
  if (callback) net::post(io, std::move(callback));
}

Result<std::unique_ptr<Server>> Server::Start(boost::asio::io_context& io, Router router,
                                              ServerOptions options) {
  auto impl = std::make_shared<Impl>(io, std::move(router), std::move(options));
  if (impl->options.tcp) FDM_RETURN_IF_ERROR(impl->OpenTcp());
  FDM_RETURN_IF_ERROR(impl->OpenUnix());
  net::dispatch(impl->strand, [impl] {
    impl->Accept(*impl->unix_acceptor, false);
    if (impl->tcp_acceptor) impl->Accept(*impl->tcp_acceptor, true);
  });
  return std::unique_ptr<Server>(new Server(std::move(impl)));
}

Server::Server(std::shared_ptr<Impl> impl) : impl_(std::move(impl)) {}

Server::~Server() {
  impl_->Stop(std::chrono::milliseconds(0), {});
  // A Stop with a grace period may be under way: destruction does not wait for it.
  net::post(impl_->strand, [impl = impl_] { impl->ForceCloseAll(); });
}

void Server::Stop(std::chrono::milliseconds grace, std::function<void()> on_stopped) {
  impl_->Stop(grace, std::move(on_stopped));
}

ServerStats Server::stats() const {
  ServerStats s;
  s.connections_accepted = impl_->accepted;
  s.connections_refused = impl_->refused;
  s.connections_open = impl_->open;
  s.requests = impl_->requests;
  s.streams_open = impl_->streams;
  s.streams_dropped = impl_->dropped;
  return s;
}

uint16_t Server::tcp_port() const { return impl_->port; }

const std::string& Server::socket_path() const { return impl_->options.unix_socket.path; }

}  // namespace fdm::api
