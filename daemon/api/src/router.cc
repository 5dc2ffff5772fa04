#include "fdm/api/router.h"

#include <algorithm>
#include <cstdio>
#include <exception>
#include <optional>
#include <set>

#include <fmt/format.h>

namespace fdm::api {
namespace {

// The segments of `path` between its slashes: "/v1/jobs/" gives {"v1", "jobs", ""}.
std::vector<std::string_view> SplitSegments(std::string_view path) {
  std::vector<std::string_view> out;
  if (path.empty() || path.front() != '/') return out;
  path.remove_prefix(1);
  while (true) {
    const size_t slash = path.find('/');
    out.push_back(path.substr(0, slash));
    if (slash == std::string_view::npos) break;
    path.remove_prefix(slash + 1);
  }
  return out;
}

bool IsParamName(std::string_view name) {
  if (name.empty() || !((name[0] >= 'a' && name[0] <= 'z') || name[0] == '_')) return false;
  return std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_';
  });
}

bool IsVersion(std::string_view segment) {
  return segment.size() >= 2 && segment[0] == 'v' &&
         std::all_of(segment.begin() + 1, segment.end(),
                     [](char c) { return c >= '0' && c <= '9'; });
}

}  // namespace

void Log(const LogFn& log, std::string_view line) {
  if (log) {
    log(line);
  } else {
    std::fprintf(stderr, "fdm api: %.*s\n", static_cast<int>(line.size()), line.data());
  }
}

Status Router::Add(std::string_view method, std::string_view pattern, Handler handler) {
  if (method.empty() ||
      !std::all_of(method.begin(), method.end(), [](char c) { return c >= 'A' && c <= 'Z'; })) {
    return Status::InvalidArgument(
        fmt::format("route method '{}' is not an upper-case word", method));
  }
  const std::vector<std::string_view> parts = SplitSegments(pattern);
  if (parts.size() < 2 || !IsVersion(parts[0])) {
    return Status::InvalidArgument(fmt::format(
        "route pattern '{}' must start with a version and name a resource, as in /v1/jobs",
        pattern));
  }
  Route route{std::string(method), std::string(pattern), {}, std::move(handler)};
  std::set<std::string_view> names;
  for (const std::string_view part : parts) {
    if (part.empty()) {
      return Status::InvalidArgument(
          fmt::format("route pattern '{}' has an empty segment", pattern));
    }
    if (part.front() == '{') {
      const std::string_view name = part.substr(1, part.size() - 2);
      if (part.back() != '}' || !IsParamName(name)) {
        return Status::InvalidArgument(fmt::format(
            "route pattern '{}': parameter '{}' must be {{name}} with name of a-z, 0-9, _", pattern,
            part));
      }
      if (!names.insert(name).second) {
        return Status::InvalidArgument(
            fmt::format("route pattern '{}' names parameter '{}' twice", pattern, name));
      }
      route.segments.push_back({std::string(name), true});
    } else {
      route.segments.push_back({std::string(part), false});
    }
  }
  for (const Route& other : routes_) {
    const bool same_shape =
        other.method == route.method && other.segments.size() == route.segments.size() &&
        std::equal(other.segments.begin(), other.segments.end(), route.segments.begin(),
                   [](const Segment& a, const Segment& b) {
                     return a.param == b.param && (a.param || a.text == b.text);
                   });
    if (same_shape) {
      return Status::InvalidArgument(fmt::format("route {} {} is registered already as {} {}",
                                                 method, pattern, other.method, other.pattern));
    }
  }
  routes_.push_back(std::move(route));
  return Status::Ok();
}

Response Router::Dispatch(Request& request, const LogFn& log) const {
  const TargetParts parts = SplitTarget(request.target);
  request.path = std::string(parts.path);
  Result<QueryParams> query = ParseQuery(parts.query);
  if (!query) return Response::FromStatus(query.error());
  request.query = std::move(*query);

  std::vector<std::string> segments;
  for (const std::string_view raw : SplitSegments(parts.path)) {
    Result<std::string> decoded = PercentDecode(raw, DecodeMode::kPath);
    if (!decoded) return Response::FromStatus(decoded.error().WithContext("path"));
    segments.push_back(std::move(*decoded));
  }

  // The best route with the request's method, and the methods of every route of this path.
  const Route* best = nullptr;
  std::set<std::string> allowed;
  auto more_specific = [](const Route& a, const Route& b) {
    for (size_t i = 0; i < a.segments.size(); ++i) {
      if (a.segments[i].param != b.segments[i].param) return !a.segments[i].param;
    }
    return false;
  };
  for (const Route& route : routes_) {
    if (route.segments.size() != segments.size()) continue;
    bool match = true;
    for (size_t i = 0; i < segments.size() && match; ++i) {
      const Segment& s = route.segments[i];
      match = s.param ? !segments[i].empty() : s.text == segments[i];
    }
    if (!match) continue;
    allowed.insert(route.method);
    if (route.method == request.method && (best == nullptr || more_specific(route, *best))) {
      best = &route;
    }
  }
  if (best == nullptr) {
    if (allowed.empty()) {
      return Response::Error(404, "not_found",
                             fmt::format("no route for {} {}", request.method, request.path));
    }
    std::string allow;
    for (const std::string& m : allowed) allow += (allow.empty() ? "" : ", ") + m;
    Response r = Response::Error(
        405, "method_not_allowed",
        fmt::format("{} is not allowed on {}; allowed: {}", request.method, request.path, allow));
    r.headers.emplace_back("Allow", allow);
    return r;
  }
  request.path_params.clear();
  for (size_t i = 0; i < segments.size(); ++i) {
    if (best->segments[i].param) request.path_params[best->segments[i].text] = segments[i];
  }
  try {
    return best->handler(request);
  } catch (const std::exception& e) {
    Log(log, fmt::format("handler of {} {} threw: {}", best->method, best->pattern, e.what()));
    return Response::Error(
        500, "internal",
        fmt::format("the handler of {} {} failed: {}", request.method, request.path, e.what()));
  } catch (...) {
    Log(log, fmt::format("handler of {} {} threw a non-standard exception", best->method,
                         best->pattern));
    return Response::Error(
        500, "internal", fmt::format("the handler of {} {} failed", request.method, request.path));
  }
}

}  // namespace fdm::api
