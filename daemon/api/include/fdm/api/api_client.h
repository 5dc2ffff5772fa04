// ApiClient: a small synchronous HTTP/1.1 client of fdmd's API, over the Unix socket or over TCP
// loopback with the bearer token; what fdmctl uses. It keeps one connection open between
// requests (reconnecting once when the server had closed an idle one), sends and receives JSON,
// and follows an event stream line by line. Every wait has a deadline.
//
// Errors say what to do: Unavailable "fdmd is not running: no socket at PATH" (or "nothing
// listens on PATH"), FailedPrecondition "permission denied on the socket PATH (owner, group, mode)"
// when the user may not connect, Unavailable naming the step for a timeout or a lost connection,
// DataError for an answer that is not HTTP. An HTTP error status is not a failed Result: it is a
// ClientResponse whose status and error body the caller reads.
//
// Thread-safety: none; one thread uses a client at a time. Different clients are independent.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "fdm/api/sse_reader.h"
#include "fdm/common/result.h"

namespace fdm::api {

struct ClientResponse {
  int status = 0;
  std::string content_type;
  std::string body;
  std::vector<std::pair<std::string, std::string>> headers;  // name as sent, value

  // The first header of that name, compared without case ("" when absent).
  std::string Header(std::string_view name) const;

  // The body as JSON (DataError naming the position when it is not).
  Result<nlohmann::json> Json() const;
  // For an error response, "CODE: MESSAGE" from its error body ("" when there is none).
  std::string ErrorText() const;
};

struct ClientOptions {
  std::chrono::milliseconds timeout{30'000};      // connect, and each request's round trip
  std::chrono::milliseconds stream_idle{60'000};  // a stream silent this long is lost
  size_t max_response_bytes = 64 * 1024 * 1024;   // larger responses are refused (DataError)
  size_t max_event_bytes = 1024 * 1024;           // one event's lines
};

class ApiClient {
 public:
  // A client of the Unix socket at `path`. Connects at the first request.
  static ApiClient Unix(std::string path, ClientOptions options = {});
  // A client of TCP `host` (an IP address) and `port`, sending `token` as the bearer token.
  static ApiClient Tcp(std::string host, uint16_t port, std::string token,
                       ClientOptions options = {});
  ~ApiClient();
  ApiClient(ApiClient&&) noexcept;
  ApiClient& operator=(ApiClient&&) noexcept;

  // Sends `method` `target` (a path with its query, already percent-encoded) with `body` as JSON
  // when given, and returns the response.
  Result<ClientResponse> Request(std::string_view method, std::string_view target,
                                 const std::optional<nlohmann::json>& body = std::nullopt);
  Result<ClientResponse> Get(std::string_view target) { return Request("GET", target); }
  // Sends raw body bytes with the given content type (uploads).
  Result<ClientResponse> RequestBytes(std::string_view method, std::string_view target,
                                      std::string_view body, std::string_view content_type);

  // Opens the event stream at `target` (a connection of its own) and calls `on_event` for each
  // event in order until it returns false (then Ok). Unavailable when the server ends the stream
  // (it stopped, or dropped this client for falling behind) or it is silent for stream_idle; a
  // non-200 answer is an error naming its status and error text.
  Status Stream(std::string_view target, const std::function<bool(const SseEvent&)>& on_event);

  // "the socket /run/fdmd/api.sock" or "127.0.0.1 port 8080", for messages.
  std::string Where() const;

 private:
  struct Impl;
  explicit ApiClient(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace fdm::api
