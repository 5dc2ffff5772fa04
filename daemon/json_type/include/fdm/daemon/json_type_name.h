// The name of a JSON value's type, worded to follow "found" in a message: "null", "an object",
// "an array", "a string", "a boolean", "an integer", "a number with a fraction".
//
// Thread-safety: a pure function.
#pragma once

#include <string_view>

#include <nlohmann/json.hpp>

namespace fdm::daemon {

// The name of `value`'s type; a static string, never empty.
std::string_view JsonTypeName(const nlohmann::json& value);

}  // namespace fdm::daemon
