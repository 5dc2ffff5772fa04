#include "fdm/common/utf8.h"

#include <cstdint>

namespace fdm {
namespace {

// Length of the well-formed sequence at the start of `s`, or 0 when it is ill-formed; `*advance`
// is how many bytes the maximal invalid subpart covers (at least 1).
size_t ValidSequenceLength(std::string_view s, size_t* advance) {
  const auto b0 = static_cast<uint8_t>(s[0]);
  *advance = 1;
  if (b0 < 0x80) return 1;
  size_t need;
  uint8_t lo = 0x80, hi = 0xBF;  // the range of the second byte
  if (b0 >= 0xC2 && b0 <= 0xDF) {
    need = 2;
  } else if (b0 >= 0xE0 && b0 <= 0xEF) {
    need = 3;
    if (b0 == 0xE0) lo = 0xA0;  // no overlong forms
    if (b0 == 0xED) hi = 0x9F;  // no surrogates
  } else if (b0 >= 0xF0 && b0 <= 0xF4) {
    need = 4;
    if (b0 == 0xF0) lo = 0x90;
    if (b0 == 0xF4) hi = 0x8F;  // nothing past U+10FFFF
  } else {
    return 0;
  }
  for (size_t i = 1; i < need; ++i) {
    if (i >= s.size()) return 0;
    const auto b = static_cast<uint8_t>(s[i]);
    const uint8_t l = i == 1 ? lo : 0x80, h = i == 1 ? hi : 0xBF;
    if (b < l || b > h) return 0;
    *advance = i + 1;
  }
  return need;
}

}  // namespace

std::string_view SkipUtf8Bom(std::string_view text) {
  if (text.size() >= 3 && text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);
  return text;
}

bool IsValidUtf8(std::string_view text) {
  while (!text.empty()) {
    size_t advance;
    size_t n = ValidSequenceLength(text, &advance);
    if (n == 0) return false;
    text.remove_prefix(n);
  }
  return true;
}

void AppendValidUtf8(std::string& out, std::string_view text) {
  while (!text.empty()) {
    size_t advance;
    size_t n = ValidSequenceLength(text, &advance);
    if (n == 0) {
      out += "\xEF\xBF\xBD";
      text.remove_prefix(advance);
    } else {
      out.append(text.substr(0, n));
      text.remove_prefix(n);
    }
  }
}

}  // namespace fdm
