#include "http_message.h"

#include <boost/beast/http/error.hpp>

#include <fmt/format.h>

namespace fdm::api::internal {

namespace http = boost::beast::http;

Request FromBeast(BeastRequest&& message) {
  Request r;
  r.method = std::string(message.method_string());
  r.target = std::string(message.target());
  for (const auto& field : message) {
    r.headers.emplace_back(std::string(field.name_string()), std::string(field.value()));
  }
  r.body = std::move(message.body());
  return r;
}

BeastResponse ToBeast(const Response& response, bool keep_alive) {
  if (response.status < 100 || response.status > 599) {
    return ToBeast(Response::Error(500, "internal",
                                   fmt::format("the handler answered with the status {}, which "
                                               "is not an HTTP status",
                                               response.status)),
                   keep_alive);
  }
  BeastResponse out;
  out.result(static_cast<unsigned>(response.status));
  out.version(11);
  for (const auto& [name, value] : response.headers) {
    // A header a handler set may not break the message: no line ends, no empty names.
    if (name.empty() || name.find_first_of(":\r\n") != std::string::npos ||
        value.find_first_of("\r\n") != std::string::npos) {
      return ToBeast(Response::Error(
                         500, "internal",
                         fmt::format("the handler set an invalid header '{}'", name.substr(0, 60))),
                     keep_alive);
    }
    out.set(name, value);
  }
  if (!(response.body.is_null() && response.status == 204)) {
    try {
      out.body() = response.body.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
    } catch (const nlohmann::json::exception& e) {
      return ToBeast(
          Response::Error(500, "internal",
                          fmt::format("the response could not be written: {}", e.what())),
          keep_alive);
    }
    out.body().push_back('\n');
    out.set(http::field::content_type, "application/json");
  }
  out.keep_alive(keep_alive);
  out.prepare_payload();
  return out;
}

Response ForParseError(const boost::beast::error_code& ec, size_t header_limit, size_t body_limit,
                       std::optional<uint64_t> content_length) {
  if (ec == http::error::body_limit) {
    const auto mib = [](uint64_t bytes) { return static_cast<double>(bytes) / (1024.0 * 1024.0); };
    return Response::Error(
        413, "payload_too_large",
        content_length
            ? fmt::format("the request body of {} bytes ({:.1f} MiB) is over the limit of {} bytes "
                          "({:.1f} MiB)",
                          *content_length, mib(*content_length), body_limit, mib(body_limit))
            : fmt::format("the request body is over the limit of {} bytes ({:.1f} MiB)", body_limit,
                          mib(body_limit)));
  }
  if (ec == http::error::header_limit) {
    return Response::Error(
        431, "headers_too_large",
        fmt::format("the request line and headers are over the limit of {} bytes", header_limit));
  }
  return Response::Error(400, "bad_request",
                         fmt::format("malformed HTTP request: {}", ec.message()));
}

bool BearerMatches(std::string_view authorization, std::string_view token) {
  constexpr std::string_view kScheme = "Bearer ";
  if (token.empty()) return false;
  std::string_view given;
  if (authorization.size() > kScheme.size() && authorization.substr(0, kScheme.size()) == kScheme) {
    given = authorization.substr(kScheme.size());
  }
  // Every byte of the token is compared whatever differs first.
  volatile unsigned char diff = given.size() == token.size() ? 0 : 1;
  for (size_t i = 0; i < token.size(); ++i) {
    const auto g = static_cast<unsigned char>(i < given.size() ? given[i] : 0);
    diff = static_cast<unsigned char>(diff | (g ^ static_cast<unsigned char>(token[i])));
  }
  return diff == 0;
}

}  // namespace fdm::api::internal
