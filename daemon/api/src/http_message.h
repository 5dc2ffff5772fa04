// The transport's conversions between Beast's messages and the API's Request and Response, and
// the answers to requests that never reach the router (limits, parse errors, authorisation).
// Internal to fdm_api (and its fuzz target): the public headers carry no Beast.
#pragma once

#include <cstdint>
#include <optional>

#include <boost/beast/core/error.hpp>
#include <boost/beast/http/message.hpp>
#include <boost/beast/http/string_body.hpp>

#include <string_view>

#include "fdm/api/request.h"
#include "fdm/api/response.h"

namespace fdm::api::internal {

using BeastRequest = boost::beast::http::request<boost::beast::http::string_body>;
using BeastResponse = boost::beast::http::response<boost::beast::http::string_body>;

// The Request for a parsed message: method, target, headers and body (path and parameters are
// the router's to fill).
Request FromBeast(BeastRequest&& message);

// The wire form of `response` (not an event stream), keeping the connection open if
// `keep_alive`. A body that cannot be serialised (invalid UTF-8 is replaced, so only a bug gets
// here) becomes a 500 error.
BeastResponse ToBeast(const Response& response, bool keep_alive);

// The answer to a request the parser refused: 413 "payload_too_large" for a body over the limit
// (naming the body's size when its Content-Length gave it), 431 "headers_too_large" for a header
// over it, 400 "bad_request" naming the fault otherwise.
Response ForParseError(const boost::beast::error_code& ec, size_t header_limit, size_t body_limit,
                       std::optional<uint64_t> content_length = std::nullopt);

// True when the Authorization header value is "Bearer <token>" with exactly `token`; the time
// taken depends only on the length of `token`.
bool BearerMatches(std::string_view authorization, std::string_view token);

}  // namespace fdm::api::internal
