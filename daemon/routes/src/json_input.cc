#include "json_input.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "fdm/api/safe_name.h"
#include "fdm/common/utf8.h"
#include "fdm/routes/routes.h"

namespace fdm::routes::internal {
namespace {

constexpr size_t kQuoteBytes = 64;

Status Wrong(std::string_view path, std::string_view expected, const json& found) {
  return Status::InvalidArgument(fmt::format(
      "{}: expected {}, found {}", path.empty() ? "the body" : path, expected, TypeName(found)));
}

}  // namespace

std::string Quote(std::string_view text) {
  if (text.size() <= kQuoteBytes) return fmt::format("'{}'", text);
  return fmt::format("'{}...'", text.substr(0, kQuoteBytes));
}

std::string MemberPath(std::string_view path, std::string_view key) {
  return path.empty() ? std::string(key) : fmt::format("{}.{}", path, key);
}

Status CheckObject(const json& value, std::string_view path,
                   std::initializer_list<std::string_view> known) {
  if (!value.is_object()) return Wrong(path, "an object", value);
  for (const auto& [key, member] : value.items()) {
    if (std::find(known.begin(), known.end(), key) == known.end()) {
      return Status::InvalidArgument(fmt::format("{}: unknown key {} (known: {})",
                                                 path.empty() ? "the body" : path, Quote(key),
                                                 fmt::join(known, ", ")));
    }
  }
  return Status::Ok();
}

const json* Find(const json& object, std::string_view key) {
  const auto it = object.find(key);
  return it == object.end() ? nullptr : &*it;
}

Result<std::string> AsString(const json& value, std::string_view path) {
  if (!value.is_string()) return Wrong(path, "a string", value);
  return value.get<std::string>();
}

Result<int64_t> AsInteger(const json& value, std::string_view path, int64_t min, int64_t max) {
  int64_t n = 0;
  if (value.is_number_unsigned()) {
    const uint64_t u = value.get<uint64_t>();
    if (u > static_cast<uint64_t>(max)) {
      return Status::InvalidArgument(fmt::format("{}: {} is not {} to {}", path, u, min, max));
    }
    n = static_cast<int64_t>(u);
  } else if (value.is_number_integer()) {
    n = value.get<int64_t>();
  } else {
    return Wrong(path, "an integer", value);
  }
  if (n < min || n > max) {
    return Status::InvalidArgument(fmt::format("{}: {} is not {} to {}", path, n, min, max));
  }
  return n;
}

Result<double> AsFiniteNumber(const json& value, std::string_view path) {
  if (!value.is_number()) return Wrong(path, "a number", value);
  const double x = value.get<double>();
  if (!std::isfinite(x)) {
    return Status::InvalidArgument(fmt::format("{}: the number is not finite", path));
  }
  return x;
}

Result<int64_t> ParseCount(std::string_view text, std::string_view what, int64_t min, int64_t max) {
  if (text.empty() || text.size() > 18 ||
      text.find_first_not_of("0123456789") != std::string_view::npos) {
    return Status::InvalidArgument(fmt::format("{} {} is not a decimal number", what, Quote(text)));
  }
  int64_t n = 0;
  for (char c : text) n = n * 10 + (c - '0');
  if (n < min || n > max) {
    return Status::InvalidArgument(fmt::format("{} {} is not {} to {}", what, n, min, max));
  }
  return n;
}

Result<int64_t> ParseId(std::string_view text, std::string_view what) {
  if (text.empty() || text.size() > 18 || text[0] < '1' || text[0] > '9' ||
      text.find_first_not_of("0123456789") != std::string_view::npos) {
    return Status::InvalidArgument(
        fmt::format("{} {} is not a positive decimal integer (1, 2, ...)", what, Quote(text)));
  }
  int64_t n = 0;
  for (char c : text) n = n * 10 + (c - '0');
  return n;
}

Status CheckName(std::string_view name, std::string_view what) {
  if (api::IsSafeName(name)) return Status::Ok();
  return Status::InvalidArgument(
      fmt::format("{} {} is not a name: a name is 1 to {} bytes of A-Z a-z 0-9 . _ -, not "
                  "starting with . or -",
                  what, Quote(name), api::kMaxSafeNameLength));
}

Status CheckQuery(const api::Request& request, std::initializer_list<std::string_view> known) {
  for (size_t i = 0; i < request.query.size(); ++i) {
    const std::string& key = request.query[i].first;
    if (std::find(known.begin(), known.end(), key) == known.end()) {
      if (known.size() == 0) {
        return Status::InvalidArgument(
            fmt::format("unknown query parameter {}: this endpoint takes none", Quote(key)));
      }
      return Status::InvalidArgument(fmt::format("unknown query parameter {} (known: {})",
                                                 Quote(key), fmt::join(known, ", ")));
    }
    for (size_t j = 0; j < i; ++j) {
      if (request.query[j].first == key) {
        return Status::InvalidArgument(
            fmt::format("the query parameter {} is given twice", Quote(key)));
      }
    }
  }
  return Status::Ok();
}

Result<std::optional<json>> OptionalBody(const api::Request& request) {
  if (request.body.empty()) return std::optional<json>();
  FDM_ASSIGN_OR_RETURN(json body, request.Json());
  return std::optional<json>(std::move(body));
}

Result<std::string> ActorOf(const std::optional<json>& body) {
  if (!body) return std::string("api");
  const json* actor = Find(*body, "actor");
  if (actor == nullptr) return std::string("api");
  FDM_ASSIGN_OR_RETURN(std::string text, AsString(*actor, "actor"));
  if (text.empty() || text.size() > kMaxActorBytes) {
    return Status::InvalidArgument(
        fmt::format("actor: {} bytes; an actor has 1 to {}", text.size(), kMaxActorBytes));
  }
  if (!IsValidUtf8(text)) return Status::InvalidArgument("actor: not UTF-8");
  for (unsigned char c : text) {
    if (c < 0x20 || c == 0x7f) {
      return Status::InvalidArgument(
          fmt::format("actor: holds the control character {:#04x}", static_cast<int>(c)));
    }
  }
  return text;
}

Result<std::string> OptionalActor(const api::Request& request) {
  FDM_ASSIGN_OR_RETURN(const std::optional<json> body, OptionalBody(request));
  if (body) FDM_RETURN_IF_ERROR(CheckObject(*body, "", {"actor"}));
  return ActorOf(body);
}

}  // namespace fdm::routes::internal
