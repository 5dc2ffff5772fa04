// Request: what a route handler is given. The transport fills it from one HTTP/1.1 request that
// fit the server's limits: the method as sent, the path parameters of the matched route and the
// query parameters (both percent-decoded, never otherwise checked: see safe_name.h), the request
// headers, and the body bytes. The body is parsed as JSON only when the handler asks.
//
// Thread-safety: a value type; a handler gets its own.
#pragma once

#include <functional>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "fdm/api/url.h"
#include "fdm/common/result.h"

namespace fdm::api {

// Deeper JSON bodies are refused (DataError) before a tree is built.
inline constexpr int kMaxJsonDepth = 64;

struct Request {
  std::string method;  // "GET", "POST", ...
  std::string target;  // as sent: "/v1/jobs/a%20b?state=done"
  std::string path;    // the target's path, still encoded: "/v1/jobs/a%20b"
  std::map<std::string, std::string, std::less<>> path_params;  // {"id": "a b"}
  QueryParams query;                                            // [("state", "done")]
  std::vector<std::pair<std::string, std::string>> headers;     // name as sent, value
  std::string body;

  // The decoded path parameter `name` ("" when the route has none of that name).
  std::string_view Param(std::string_view name) const;
  // The first value of the query parameter `key`, if it was sent.
  std::optional<std::string_view> Query(std::string_view key) const;
  // The first header of that name, compared without case.
  std::optional<std::string_view> Header(std::string_view name) const;

  // The body as JSON. DataError naming the line, column and byte of the first fault ("malformed
  // JSON at line 1, column 9 (byte 8): syntax error ..."), an empty body, or nesting deeper than
  // kMaxJsonDepth.
  Result<nlohmann::json> Json() const;
};

// Parses `text` as one JSON document with Request::Json's rules and messages.
Result<nlohmann::json> ParseJsonBody(std::string_view text);

}  // namespace fdm::api
