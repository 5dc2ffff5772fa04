// Where each key of a JSON document is: the line of every key path ("machines[1].baud") and the
// keys an object repeats, which nlohmann-json would silently collapse to the last one. Reads a
// document that has already parsed (comments allowed), so it assumes well-formed text. Keys are
// taken as written: a key spelt with escapes ("na\u006de") is placed by its enclosing object.
//
// Thread-safety: a value type.
#pragma once

#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace fdm::daemon {

struct RepeatedKey {
  std::string key_path;
  int line = 0;
  int first_line = 0;
};

struct JsonPositions {
  std::map<std::string, int, std::less<>> lines;  // key path -> 1-based line ("" the document)
  std::vector<RepeatedKey> repeated;

  // The line of `key_path`, else of the nearest enclosing path that has one; 0 if none.
  int LineOf(std::string_view key_path) const;
};

// REQUIRES: `text` is JSON that nlohmann-json parses with comments ignored.
JsonPositions FindJsonPositions(std::string_view text);

// "a.b", "a[2]": the path of a member or an element of `parent`.
std::string MemberPath(std::string_view parent, std::string_view key);
std::string ElementPath(std::string_view parent, size_t index);

}  // namespace fdm::daemon
