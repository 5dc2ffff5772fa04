// IsSafeName: the check a handler applies to a name taken from a request (a path parameter, a
// query value, a JSON member) before it names a file or a record with it. The transport passes
// names on decoded and unchecked ("..", "a/b", NUL bytes and all): only the handler knows what a
// name may be, so every handler that turns a name into a path must validate it, with this or
// with a stricter rule of its own.
//
// Thread-safety: a pure function.
#pragma once

#include <cstddef>
#include <string_view>

namespace fdm::api {

// True when `name` is 1 to `max_length` bytes of A-Z a-z 0-9 '.' '_' '-', does not start with
// '.' or '-' (no "..", no hidden files, no option-like names). Such a name is one path component
// that stays inside the folder it is joined to.
inline constexpr size_t kMaxSafeNameLength = 128;
bool IsSafeName(std::string_view name, size_t max_length = kMaxSafeNameLength);

}  // namespace fdm::api
