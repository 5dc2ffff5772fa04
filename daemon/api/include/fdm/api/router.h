// Router: versioned routes and their handlers. A route is a method and a pattern whose first
// segment is a version ("/v1/jobs/{id}/events"): literal segments match exactly (after
// percent-decoding), a "{name}" segment matches any one non-empty segment and hands it to the
// handler decoded, so "%2F" and ".." arrive as "/" and ".." inside the one parameter (the handler
// validates names: safe_name.h). Where several patterns match a path, the one whose first
// differing segment is literal wins.
//
// Dispatch never throws and always answers: 404 "not_found" for a path no route has, 405
// "method_not_allowed" with an Allow header for a path whose routes have other methods, 400
// "bad_request" for a bad percent escape in the path or the query, and 500 "internal" (the
// exception's text logged) when a handler throws.
//
// Thread-safety: Add before the server starts; Dispatch is const and may run on several threads
// at once (handlers must then be thread-safe themselves).
#pragma once

#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "fdm/api/request.h"
#include "fdm/api/response.h"
#include "fdm/common/status.h"

namespace fdm::api {

using Handler = std::function<Response(const Request&)>;
// Where the transport's messages go (one line each, no newline); the daemon sends them to its
// log. Empty: standard error.
using LogFn = std::function<void(std::string_view line)>;

class Router {
 public:
  // Registers `handler` for `method` (upper case, e.g. "GET") and `pattern`. InvalidArgument
  // naming the fault: a pattern not starting with "/vN/", an empty segment, a parameter name
  // other than [a-z_][a-z0-9_]* or used twice, a method not upper case, or the same method and
  // pattern shape registered before.
  Status Add(std::string_view method, std::string_view pattern, Handler handler);

  // Fills request.path, path_params and query from request.target, runs the matching handler
  // and returns its response, or the error response described above.
  Response Dispatch(Request& request, const LogFn& log = {}) const;

  size_t size() const { return routes_.size(); }

 private:
  struct Segment {
    std::string text;  // the literal, or the parameter's name
    bool param = false;
  };
  struct Route {
    std::string method;
    std::string pattern;
    std::vector<Segment> segments;
    Handler handler;
  };
  std::vector<Route> routes_;
};

// Writes `line` to the log, or to standard error when it is empty.
void Log(const LogFn& log, std::string_view line);

}  // namespace fdm::api
