// JsonWriter: builds a JSON document into a string, with correct escaping and number formatting
// (non-finite numbers become null, since JSON has no NaN). Pretty-printed with two-space indent
// unless constructed compact. Misuse (a value where a key is due) is a bug and asserts.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace fdm {

class JsonWriter {
 public:
  explicit JsonWriter(bool pretty = true) : pretty_(pretty) {}

  JsonWriter& BeginObject();
  JsonWriter& EndObject();
  JsonWriter& BeginArray();
  JsonWriter& EndArray();
  // The key of the next member. REQUIRES: inside an object, no key pending.
  JsonWriter& Key(std::string_view key);

  JsonWriter& String(std::string_view value);
  JsonWriter& Number(double value);
  JsonWriter& Int(int64_t value);
  JsonWriter& UInt(uint64_t value);
  JsonWriter& Bool(bool value);
  JsonWriter& Null();

  // Shorthands for Key(k) followed by a value.
  JsonWriter& Member(std::string_view k, std::string_view v) { return Key(k).String(v); }
  JsonWriter& Member(std::string_view k, const char* v) { return Key(k).String(v); }
  JsonWriter& Member(std::string_view k, double v) { return Key(k).Number(v); }
  JsonWriter& Member(std::string_view k, int v) { return Key(k).Int(v); }
  JsonWriter& Member(std::string_view k, int64_t v) { return Key(k).Int(v); }
  JsonWriter& Member(std::string_view k, uint64_t v) { return Key(k).UInt(v); }
  JsonWriter& Member(std::string_view k, uint32_t v) { return Key(k).UInt(v); }
  JsonWriter& Member(std::string_view k, bool v) { return Key(k).Bool(v); }

  // The document so far. Complete once every Begin has its End.
  const std::string& str() const { return out_; }

 private:
  // Begins or ends an object (true) or an array (false).
  JsonWriter& Open(bool is_object);
  JsonWriter& Close(bool is_object);
  void BeforeValue();
  void NewLine();

  struct Frame {
    bool is_object;
    bool empty = true;
  };
  bool pretty_;
  bool key_pending_ = false;
  std::vector<Frame> stack_;
  std::string out_;
};

// Appends `value` to `out` as a quoted JSON string.
void AppendJsonString(std::string& out, std::string_view value);

}  // namespace fdm
