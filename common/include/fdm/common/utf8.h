// UTF-8 at the edges: input files may start with a byte-order mark, and names that reach a JSON
// document (file names, STL solid names) may not be valid UTF-8 at all.
//
// Thread-safety: pure functions.
#pragma once

#include <string>
#include <string_view>

namespace fdm {

// `text` without a leading UTF-8 byte-order mark (EF BB BF), if it has one.
std::string_view SkipUtf8Bom(std::string_view text);

// True when `text` is well-formed UTF-8 (no overlong forms, surrogates or values past U+10FFFF).
bool IsValidUtf8(std::string_view text);

// Appends `text` to `out`, replacing each ill-formed sequence with U+FFFD (the replacement
// character), as the Unicode standard recommends: one replacement per maximal invalid subpart.
void AppendValidUtf8(std::string& out, std::string_view text);

}  // namespace fdm
