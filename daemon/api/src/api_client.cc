#include "fdm/api/api_client.h"

#include <grp.h>
#include <pwd.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstdint>
#include <limits>
#include <optional>
#include <variant>
#include <vector>

#include <boost/asio/connect.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/local/stream_protocol.hpp>
#include <boost/beast/core/flat_buffer.hpp>
#include <boost/beast/core/string.hpp>
#include <boost/beast/http/buffer_body.hpp>
#include <boost/beast/http/error.hpp>
#include <boost/beast/http/message.hpp>
#include <boost/beast/http/parser.hpp>
#include <boost/beast/http/read.hpp>
#include <boost/beast/http/span_body.hpp>
#include <boost/beast/http/string_body.hpp>
#include <boost/beast/http/write.hpp>

#include <fmt/format.h>

#include "fdm/api/request.h"

namespace fdm::api {
namespace {

namespace net = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
using Local = net::local::stream_protocol;
using Tcp = net::ip::tcp;
using error_code = boost::system::error_code;
using Socket = std::variant<Local::socket, Tcp::socket>;

// The name of user `uid` or group `gid`, or the number when it has none.
template <typename Entry, typename Lookup>
std::string NameOf(unsigned id, Lookup lookup, char* Entry::*name) {
  std::vector<char> buffer(1024);
  Entry entry{};
  Entry* found = nullptr;
  int rc = 0;
  while ((rc = lookup(id, &entry, buffer.data(), buffer.size(), &found)) == ERANGE &&
         buffer.size() < (1u << 20)) {
    buffer.resize(buffer.size() * 2);
  }
  if (rc != 0 || found == nullptr) return std::to_string(id);
  return entry.*name;
}

bool IsBrokenConnection(const error_code& ec) {
  return ec == net::error::broken_pipe || ec == net::error::connection_reset ||
         ec == net::error::eof || ec == http::error::end_of_stream;
}

}  // namespace

Result<nlohmann::json> ClientResponse::Json() const { return ParseJsonBody(body); }

std::string ClientResponse::Header(std::string_view name) const {
  for (const auto& [k, v] : headers) {
    if (beast::iequals(k, beast::string_view(name.data(), name.size()))) return v;
  }
  return "";
}

std::string ClientResponse::ErrorText() const {
  Result<nlohmann::json> j = Json();
  if (!j || !j->is_object() || !j->contains("error") || !(*j)["error"].is_object()) return "";
  const nlohmann::json& e = (*j)["error"];
  return fmt::format("{}: {}", e.value("code", ""), e.value("message", ""));
}

struct ApiClient::Impl {
  bool tcp = false;
  std::string path;  // Unix
  std::string host;  // TCP
  uint16_t port = 0;
  std::string token;
  ClientOptions options;
  net::io_context io;

  // Runs `io` until the operation that sets `done` completes, at most `timeout`; on timeout the
  // socket is closed (the operation ends aborted) and true is returned.
  bool RunFor(std::chrono::milliseconds timeout, const std::optional<error_code>& done,
              Socket& socket) {
    io.restart();
    io.run_for(timeout);
    if (done) return false;
    std::visit([](auto& s) { s.close(); }, socket);
    io.restart();
    io.run();
    return true;
  }

  std::string Where() const {
    return tcp ? fmt::format("{} port {}", host, port) : fmt::format("the socket {}", path);
  }

  // Why connecting to the Unix socket failed, in words that say what to do.
  Status UnixConnectError(const error_code& ec) const {
    if (ec == boost::system::errc::no_such_file_or_directory) {
      return Status::Unavailable(fmt::format("fdmd is not running: no socket at {}", path));
    }
    if (ec == boost::system::errc::connection_refused) {
      return Status::Unavailable(fmt::format(
          "fdmd is not running: nothing listens on {} (a socket left by an earlier run)", path));
    }
    if (ec == boost::system::errc::permission_denied ||
        ec == boost::system::errc::operation_not_permitted) {
      struct stat st {};
      if (::stat(path.c_str(), &st) != 0) {
        return Status::FailedPrecondition(
            fmt::format("permission denied on the socket {} (or a folder above it)", path));
      }
      const std::string group_name = NameOf<struct group>(st.st_gid, ::getgrgid_r, &group::gr_name);
      return Status::FailedPrecondition(fmt::format(
          "permission denied on the socket {} (owner {}, group {}, mode {:04o}): run as a member "
          "of the group {}",
          path, NameOf<struct passwd>(st.st_uid, ::getpwuid_r, &passwd::pw_name), group_name,
          st.st_mode & 07777, group_name));
    }
    return Status::Unavailable(fmt::format("cannot connect to {}: {}", Where(), ec.message()));
  }

  Result<Socket> Connect() {
    std::optional<error_code> done;
    if (tcp) {
      error_code ec;
      const net::ip::address address = net::ip::make_address(host, ec);
      if (ec) return Status::InvalidArgument(fmt::format("'{}' is not an IP address", host));
      Socket socket(std::in_place_type<Tcp::socket>, io);
      std::get<Tcp::socket>(socket).async_connect(Tcp::endpoint(address, port),
                                                  [&](const error_code& e) { done = e; });
      if (RunFor(options.timeout, done, socket)) {
        return Status::Unavailable(fmt::format("connecting to {} timed out", Where()));
      }
      if (*done == boost::system::errc::connection_refused) {
        return Status::Unavailable(
            fmt::format("fdmd is not running: nothing listens on {}", Where()));
      }
      if (*done)
        return Status::Unavailable(
            fmt::format("cannot connect to {}: {}", Where(), done->message()));
      return socket;
    }
    Socket socket(std::in_place_type<Local::socket>, io);
    std::get<Local::socket>(socket).async_connect(Local::endpoint(path),
                                                  [&](const error_code& e) { done = e; });
    if (RunFor(options.timeout, done, socket)) {
      return Status::Unavailable(fmt::format("connecting to {} timed out", Where()));
    }
    if (*done) return UnixConnectError(*done);
    return socket;
  }

  // The request refers to `body`, which must outlive it: an upload is never copied.
  using Request = http::request<http::span_body<const char>>;
  Request Message(std::string_view method, std::string_view target, std::string_view body,
                  std::string_view content_type) {
    Request req;
    req.method_string(beast::string_view(method.data(), method.size()));
    req.target(beast::string_view(target.data(), target.size()));
    req.version(11);
    if (tcp) {
      req.set(http::field::host, host.find(':') == std::string::npos
                                     ? fmt::format("{}:{}", host, port)
                                     : fmt::format("[{}]:{}", host, port));
    } else {
      req.set(http::field::host, "fdmd");
    }
    if (tcp) req.set(http::field::authorization, "Bearer " + token);
    if (!body.empty() || method == "POST" || method == "PUT" || method == "PATCH") {
      req.set(http::field::content_type,
              beast::string_view(content_type.data(), content_type.size()));
      req.body() = http::span_body<const char>::value_type(body.data(), body.size());
    }
    req.keep_alive(true);
    req.prepare_payload();
    return req;
  }

  // Writes `req` on `socket`; an error except a connection the server closed (which may still
  // have left its answer to read).
  Status Write(Socket& socket, Request& req, bool* broken) {
    std::optional<error_code> done;
    std::visit(
        [&](auto& s) { http::async_write(s, req, [&](const error_code& e, size_t) { done = e; }); },
        socket);
    if (RunFor(options.timeout, done, socket)) {
      return Status::Unavailable(fmt::format("sending the request to {} timed out", Where()));
    }
    *broken = *done && IsBrokenConnection(*done);
    if (*done && !*broken) {
      return Status::Unavailable(
          fmt::format("sending the request to {}: {}", Where(), done->message()));
    }
    return Status::Ok();
  }

  std::optional<Socket> connection;  // kept between requests
  beast::flat_buffer buffer;

  Result<ClientResponse> RoundTrip(std::string_view method, std::string_view target,
                                   std::string_view body, std::string_view content_type) {
    for (int attempt = 0;; ++attempt) {
      const bool reused = connection.has_value();
      if (!connection) {
        FDM_ASSIGN_OR_RETURN(Socket s, Connect());
        connection.emplace(std::move(s));
        buffer.clear();
      }
      auto req = Message(method, target, body, content_type);
      bool broken = false;
      Status written = Write(*connection, req, &broken);
      if (!written.ok()) {
        connection.reset();
        return written;
      }
      http::response_parser<http::string_body> parser;
      parser.body_limit(options.max_response_bytes);
      std::optional<error_code> done;
      std::visit(
          [&](auto& s) {
            http::async_read(s, buffer, parser, [&](const error_code& e, size_t) { done = e; });
          },
          *connection);
      if (RunFor(options.timeout, done, *connection)) {
        connection.reset();
        return Status::Unavailable(fmt::format("{} did not answer {} {} within {} ms", Where(),
                                               method, target, options.timeout.count()));
      }
      if (*done) {
        connection.reset();
        // A kept connection the server had closed while idle: it never saw this request.
        if (reused && attempt == 0 && !parser.got_some() && IsBrokenConnection(*done)) continue;
        if (IsBrokenConnection(*done)) {
          return Status::Unavailable(fmt::format("{} closed the connection before answering {} {}",
                                                 Where(), method, target));
        }
        if (*done == http::error::body_limit) {
          return Status::DataError(fmt::format("the answer to {} {} is over {} bytes", method,
                                               target, options.max_response_bytes));
        }
        return Status::DataError(
            fmt::format("the answer of {} is not HTTP: {}", Where(), done->message()));
      }
      auto& res = parser.get();
      ClientResponse out;
      out.status = static_cast<int>(res.result_int());
      out.content_type = std::string(res[http::field::content_type]);
      out.body = std::move(res.body());
      for (const auto& field : res) {
        out.headers.emplace_back(std::string(field.name_string()), std::string(field.value()));
      }
      if (!res.keep_alive() || broken) connection.reset();
      return out;
    }
  }

  Status Stream(std::string_view target, const std::function<bool(const SseEvent&)>& on_event) {
    FDM_ASSIGN_OR_RETURN(Socket socket, Connect());
    auto req = Message("GET", target, "", "");
    req.set(http::field::accept, "text/event-stream");
    bool broken = false;
    FDM_RETURN_IF_ERROR(Write(socket, req, &broken));
    beast::flat_buffer stream_buffer;
    http::response_parser<http::buffer_body> parser;
    parser.body_limit(std::numeric_limits<std::uint64_t>::max());  // a stream has no length
    std::optional<error_code> done;
    std::visit(
        [&](auto& s) {
          http::async_read_header(s, stream_buffer, parser,
                                  [&](const error_code& e, size_t) { done = e; });
        },
        socket);
    if (RunFor(options.timeout, done, socket)) {
      return Status::Unavailable(fmt::format("{} did not answer GET {}", Where(), target));
    }
    if (*done) {
      return Status::Unavailable(
          fmt::format("{} did not answer GET {}: {}", Where(), target, done->message()));
    }
    const int status = static_cast<int>(parser.get().result_int());
    const std::string content_type(parser.get()[http::field::content_type]);
    if (status == 200 && content_type.rfind("text/event-stream", 0) != 0) {
      return Status::DataError(
          fmt::format("GET {} answered {}, not an event stream", target,
                      content_type.empty() ? "no content type" : content_type));
    }
    std::array<char, 16 * 1024> chunk{};
    std::string error_body;
    SseReader reader(options.max_event_bytes);
    while (!parser.is_done()) {
      parser.get().body().data = chunk.data();
      parser.get().body().size = chunk.size();
      done.reset();
      std::visit(
          [&](auto& s) {
            http::async_read_some(s, stream_buffer, parser,
                                  [&](const error_code& e, size_t) { done = e; });
          },
          socket);
      if (RunFor(status == 200 ? options.stream_idle : options.timeout, done, socket)) {
        return Status::Unavailable(fmt::format("the event stream {} of {} was silent for {} ms",
                                               target, Where(), options.stream_idle.count()));
      }
      if (*done && *done != http::error::need_buffer) {
        if (IsBrokenConnection(*done) || *done == http::error::partial_message) break;
        return Status::Unavailable(
            fmt::format("the event stream {} of {}: {}", target, Where(), done->message()));
      }
      const size_t n = chunk.size() - parser.get().body().size;
      const std::string_view bytes(chunk.data(), n);
      if (status != 200) {
        if (error_body.size() < options.max_event_bytes) error_body.append(bytes);
        continue;
      }
      FDM_ASSIGN_OR_RETURN(const bool go_on, reader.Feed(bytes, on_event));
      if (!go_on) return Status::Ok();
    }
    if (status != 200) {
      ClientResponse r;
      r.status = status;
      r.body = std::move(error_body);
      return Status::Unavailable(
          fmt::format("GET {} answered {} {}", target, status, r.ErrorText()));
    }
    return Status::Unavailable(fmt::format(
        "the event stream {} ended: fdmd stopped, or dropped this client for falling behind",
        target));
  }
};

ApiClient ApiClient::Unix(std::string path, ClientOptions options) {
  auto impl = std::make_unique<Impl>();
  impl->path = std::move(path);
  impl->options = options;
  return ApiClient(std::move(impl));
}

ApiClient ApiClient::Tcp(std::string host, uint16_t port, std::string token,
                         ClientOptions options) {
  auto impl = std::make_unique<Impl>();
  impl->tcp = true;
  impl->host = std::move(host);
  impl->port = port;
  impl->token = std::move(token);
  impl->options = options;
  return ApiClient(std::move(impl));
}

ApiClient::ApiClient(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
ApiClient::~ApiClient() = default;
ApiClient::ApiClient(ApiClient&&) noexcept = default;
ApiClient& ApiClient::operator=(ApiClient&&) noexcept = default;

Result<ClientResponse> ApiClient::Request(std::string_view method, std::string_view target,
                                          const std::optional<nlohmann::json>& body) {
  const std::string text = body ? body->dump() : std::string();
  return impl_->RoundTrip(method, target, text, "application/json");
}

Result<ClientResponse> ApiClient::RequestBytes(std::string_view method, std::string_view target,
                                               std::string_view body,
                                               std::string_view content_type) {
  return impl_->RoundTrip(method, target, body, content_type);
}

Status ApiClient::Stream(std::string_view target,
                         const std::function<bool(const SseEvent&)>& on_event) {
  return impl_->Stream(target, on_event);
}

std::string ApiClient::Where() const { return impl_->Where(); }

}  // namespace fdm::api
