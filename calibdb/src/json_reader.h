// A strict JSON reader (RFC 8259) into a small value tree, for the import documents. Any bytes
// are accepted: malformed text is a DataError naming the line and column. Nesting deeper than
// 64 levels and duplicate keys in one object are refused.
//
// Thread-safety: pure function; JsonValue is a value type.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "fdm/common/result.h"

namespace fdm::calibdb {

struct JsonValue {
  enum class Type { kNull, kBool, kNumber, kString, kArray, kObject };
  Type type = Type::kNull;
  bool boolean = false;
  double number = 0.0;
  std::string string;
  std::vector<JsonValue> array;
  // An object's members in document order: keys[i] names values[i]. (Two vectors, since a
  // pair cannot hold the still incomplete JsonValue.)
  std::vector<std::string> keys;
  std::vector<JsonValue> values;

  // The member `key` of an object, or null when absent (or not an object).
  const JsonValue* Find(std::string_view key) const;
};

// "null", "boolean", "number", "string", "array", "object".
std::string_view JsonTypeName(JsonValue::Type type);

Result<JsonValue> ParseJson(std::string_view text);

}  // namespace fdm::calibdb
