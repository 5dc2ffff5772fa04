// Strict reading of what a request sends: JSON members of known names and types, decimal ids
// and counts, names, the actor. Every failure is InvalidArgument whose message names the member
// or parameter ("parts[1].corner_mm: expected an array of 3 numbers, found a string"), for a
// 400 "bad_request". Values from requests are echoed in messages cut to 64 bytes.
//
// Thread-safety: pure functions.
#pragma once

#include <cstdint>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "fdm/api/request.h"
#include "fdm/common/result.h"
#include "fdm/daemon/json_type_name.h"

namespace fdm::routes::internal {

using nlohmann::json;

// `text` in single quotes, cut to 64 bytes ("..." after), for messages.
std::string Quote(std::string_view text);
// "a string", "an integer", "null", "an object", ... for messages, worded as the configuration
// file's mistakes word them.
inline std::string_view TypeName(const json& value) { return daemon::JsonTypeName(value); }
// The path of `key` inside the member at `path`: "parts[1].name", or "name" at the top.
std::string MemberPath(std::string_view path, std::string_view key);

// `value` is an object whose keys are all in `known`; `path` names it ("" for the body).
Status CheckObject(const json& value, std::string_view path,
                   std::initializer_list<std::string_view> known);
// The member `key` of an object, or null when it is absent.
const json* Find(const json& object, std::string_view key);

Result<std::string> AsString(const json& value, std::string_view path);
// An integer (no fraction, no exponent form that is not whole) in [min, max].
Result<int64_t> AsInteger(const json& value, std::string_view path, int64_t min, int64_t max);
Result<double> AsFiniteNumber(const json& value, std::string_view path);

// A positive decimal integer of at most 18 digits, no sign, no leading zero ("12abc", "-1",
// "0", "" are refused). `what` names it: "the job id".
Result<int64_t> ParseId(std::string_view text, std::string_view what);
// A decimal count in [min, max], digits only.
Result<int64_t> ParseCount(std::string_view text, std::string_view what, int64_t min, int64_t max);

// `name` passes api::IsSafeName; `what` names it in the message ("the machine").
Status CheckName(std::string_view name, std::string_view what);

// The query's keys are all in `known`, each given once.
Status CheckQuery(const api::Request& request, std::initializer_list<std::string_view> known);

// The body as JSON, or none when it is empty (for endpoints whose body is optional).
Result<std::optional<json>> OptionalBody(const api::Request& request);

// The "actor" member of `body` (1 to kMaxActorBytes of UTF-8 without control characters), or
// "api" when there is no body or no such member.
Result<std::string> ActorOf(const std::optional<json>& body);
// The actor of a request whose body is optional and may hold only "actor".
Result<std::string> OptionalActor(const api::Request& request);

}  // namespace fdm::routes::internal
