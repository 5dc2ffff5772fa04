#include "fdm/api/request.h"

#include <strings.h>

#include <fmt/format.h>

namespace fdm::api {
namespace {

// "line L, column C (byte B)" of the byte at `offset` (0-based) of `text`; lines and columns
// count from 1.
std::string PositionOf(std::string_view text, size_t offset) {
  size_t line = 1;
  size_t line_start = 0;
  for (size_t i = 0; i < offset && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++line;
      line_start = i + 1;
    }
  }
  return fmt::format("line {}, column {} (byte {})", line, offset - line_start + 1, offset);
}

// nlohmann's what() without "[json.exception.parse_error.101] parse error at line 1, column 2: ".
std::string ParseErrorText(const std::string& what) {
  const size_t colon = what.find(": ");
  return colon == std::string::npos ? what : what.substr(colon + 2);
}

}  // namespace

std::string_view Request::Param(std::string_view name) const {
  const auto it = path_params.find(name);
  return it == path_params.end() ? std::string_view() : std::string_view(it->second);
}

std::optional<std::string_view> Request::Query(std::string_view key) const {
  for (const auto& [k, v] : query) {
    if (k == key) return std::string_view(v);
  }
  return std::nullopt;
}

std::optional<std::string_view> Request::Header(std::string_view name) const {
  for (const auto& [k, v] : headers) {
    if (k.size() == name.size() && ::strncasecmp(k.data(), name.data(), k.size()) == 0) {
      return std::string_view(v);
    }
  }
  return std::nullopt;
}

Result<nlohmann::json> Request::Json() const { return ParseJsonBody(body); }

Result<nlohmann::json> ParseJsonBody(std::string_view text) {
  if (text.empty()) return Status::DataError("malformed JSON: the request body is empty");
  bool too_deep = false;
  // The parser itself is iterative; the callback keeps it from building a deep tree (whose
  // destruction and every later walk would recurse).
  auto limit = [&](int depth, nlohmann::json::parse_event_t event, nlohmann::json&) {
    if ((event == nlohmann::json::parse_event_t::object_start ||
         event == nlohmann::json::parse_event_t::array_start) &&
        depth >= kMaxJsonDepth) {
      too_deep = true;
      return false;
    }
    return !too_deep;
  };
  try {
    nlohmann::json root = nlohmann::json::parse(text.begin(), text.end(), limit);
    if (too_deep) {
      return Status::DataError(
          fmt::format("malformed JSON: nesting deeper than {} levels", kMaxJsonDepth));
    }
    return root;
  } catch (const nlohmann::json::parse_error& e) {
    const size_t offset = e.byte > 0 ? e.byte - 1 : 0;
    return Status::DataError(fmt::format("malformed JSON at {}: {}", PositionOf(text, offset),
                                         ParseErrorText(e.what())));
  } catch (const nlohmann::json::exception& e) {
    return Status::DataError(fmt::format("malformed JSON: {}", ParseErrorText(e.what())));
  }
}

}  // namespace fdm::api
