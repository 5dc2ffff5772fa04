#include "fdm/common/json_writer.h"

#include <fmt/format.h>

#include <cassert>
#include <cmath>

#include "fdm/common/utf8.h"

namespace fdm {

void AppendJsonString(std::string& out, std::string_view raw) {
  // JSON text is UTF-8: ill-formed bytes (a file name in Latin-1) become U+FFFD, so one odd
  // name never makes a whole document unreadable.
  std::string valid;
  std::string_view value = raw;
  if (!IsValidUtf8(raw)) {
    AppendValidUtf8(valid, raw);
    value = valid;
  }
  out += '"';
  for (char c : value) {
    auto u = static_cast<unsigned char>(c);
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\r':
        out += "\\r";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        if (u < 0x20) {
          fmt::format_to(std::back_inserter(out), "\\u{:04x}", u);
        } else {
          out += c;
        }
    }
  }
  out += '"';
}

void JsonWriter::NewLine() {
  if (!pretty_) return;
  out_ += '\n';
  out_.append(stack_.size() * 2, ' ');
}

void JsonWriter::BeforeValue() {
  if (stack_.empty()) return;
  Frame& top = stack_.back();
  if (top.is_object) {
    assert(key_pending_ && "JsonWriter: value without a key inside an object");
    key_pending_ = false;
    return;
  }
  if (!top.empty) out_ += ',';
  top.empty = false;
  NewLine();
}

JsonWriter& JsonWriter::Key(std::string_view key) {
  assert(!stack_.empty() && stack_.back().is_object && !key_pending_);
  Frame& top = stack_.back();
  if (!top.empty) out_ += ',';
  top.empty = false;
  NewLine();
  AppendJsonString(out_, key);
  out_ += pretty_ ? ": " : ":";
  key_pending_ = true;
  return *this;
}

JsonWriter& JsonWriter::Open(bool is_object) {
  BeforeValue();
  out_ += is_object ? '{' : '[';
  stack_.push_back({is_object});
  return *this;
}

JsonWriter& JsonWriter::Close(bool is_object) {
  assert(!stack_.empty() && stack_.back().is_object == is_object && !key_pending_);
  bool empty = stack_.back().empty;
  stack_.pop_back();
  if (!empty) NewLine();
  out_ += is_object ? '}' : ']';
  return *this;
}

JsonWriter& JsonWriter::BeginObject() { return Open(true); }
JsonWriter& JsonWriter::EndObject() { return Close(true); }
JsonWriter& JsonWriter::BeginArray() { return Open(false); }
JsonWriter& JsonWriter::EndArray() { return Close(false); }

JsonWriter& JsonWriter::String(std::string_view value) {
  BeforeValue();
  AppendJsonString(out_, value);
  return *this;
}

JsonWriter& JsonWriter::Number(double value) {
  BeforeValue();
  if (!std::isfinite(value)) {
    out_ += "null";
    return *this;
  }
  fmt::format_to(std::back_inserter(out_), "{:.10g}", value);
  return *this;
}

JsonWriter& JsonWriter::Int(int64_t value) {
  BeforeValue();
  out_ += std::to_string(value);
  return *this;
}

JsonWriter& JsonWriter::UInt(uint64_t value) {
  BeforeValue();
  out_ += std::to_string(value);
  return *this;
}

JsonWriter& JsonWriter::Bool(bool value) {
  BeforeValue();
  out_ += value ? "true" : "false";
  return *this;
}

JsonWriter& JsonWriter::Null() {
  BeforeValue();
  out_ += "null";
  return *this;
}

}  // namespace fdm
