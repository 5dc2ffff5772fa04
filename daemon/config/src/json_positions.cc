#include "json_positions.h"

#include <fmt/format.h>

namespace fdm::daemon {
namespace {

struct Frame {
  bool array = false;
  size_t index = 0;  // arrays: the element being read
  std::string path;
  std::string key;  // objects: the member being read
  bool expect_key = true;
  std::map<std::string, int, std::less<>> keys;  // objects: key -> line
};

class Scanner {
 public:
  explicit Scanner(std::string_view text) : text_(text) {}

  JsonPositions Run() {
    out_.lines[""] = 1;
    while (pos_ < text_.size()) {
      const char c = text_[pos_];
      if (c == '\n') {
        ++line_;
        ++pos_;
      } else if (c == ' ' || c == '\t' || c == '\r') {
        ++pos_;
      } else if (c == '/' && pos_ + 1 < text_.size()) {
        SkipComment();
      } else if (c == '"') {
        String();
      } else if (c == '{' || c == '[') {
        const std::string path = ValuePath();
        Record(path);
        Frame frame;
        frame.array = c == '[';
        frame.path = path;
        stack_.push_back(std::move(frame));
        ++pos_;
      } else if (c == '}' || c == ']') {
        if (!stack_.empty()) stack_.pop_back();
        ++pos_;
      } else if (c == ',') {
        if (!stack_.empty()) {
          Frame& f = stack_.back();
          if (f.array) {
            ++f.index;
          } else {
            f.expect_key = true;
          }
        }
        ++pos_;
      } else if (c == ':') {
        ++pos_;
      } else {  // a number or a literal
        Record(ValuePath());
        while (pos_ < text_.size() && IsScalarChar(text_[pos_])) ++pos_;
      }
    }
    return std::move(out_);
  }

 private:
  static bool IsScalarChar(char c) {
    return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '+' ||
           c == '-' || c == '.';
  }

  void SkipComment() {
    if (text_[pos_ + 1] == '/') {
      while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
      return;
    }
    pos_ += 2;  // "/*"
    while (pos_ + 1 < text_.size() && !(text_[pos_] == '*' && text_[pos_ + 1] == '/')) {
      if (text_[pos_] == '\n') ++line_;
      ++pos_;
    }
    pos_ += 2;
  }

  // A string: a key when an object expects one, else a value.
  void String() {
    const size_t start = ++pos_;
    while (pos_ < text_.size() && text_[pos_] != '"') pos_ += text_[pos_] == '\\' ? 2 : 1;
    const std::string_view raw = text_.substr(start, pos_ - start);
    ++pos_;
    if (!stack_.empty() && !stack_.back().array && stack_.back().expect_key) {
      Frame& f = stack_.back();
      f.key = std::string(raw);
      f.expect_key = false;
      const std::string path = MemberPath(f.path, f.key);
      if (auto it = f.keys.find(f.key); it != f.keys.end()) {
        out_.repeated.push_back({path, line_, it->second});
      } else {
        f.keys.emplace(f.key, line_);
      }
      out_.lines[path] = line_;
      return;
    }
    Record(ValuePath());
  }

  // The path of the value starting here.
  std::string ValuePath() const {
    if (stack_.empty()) return "";
    const Frame& f = stack_.back();
    return f.array ? ElementPath(f.path, f.index) : MemberPath(f.path, f.key);
  }

  // Elements are placed where they start; members where their key is (already recorded).
  void Record(const std::string& path) { out_.lines.try_emplace(path, line_); }

  std::string_view text_;
  size_t pos_ = 0;
  int line_ = 1;
  std::vector<Frame> stack_;
  JsonPositions out_;
};

}  // namespace

int JsonPositions::LineOf(std::string_view key_path) const {
  std::string path(key_path);
  while (true) {
    if (auto it = lines.find(path); it != lines.end()) return it->second;
    const size_t cut = path.find_last_of(".[");
    if (cut == std::string::npos) return path.empty() ? 0 : LineOf("");
    path.resize(cut);
  }
}

JsonPositions FindJsonPositions(std::string_view text) { return Scanner(text).Run(); }

std::string MemberPath(std::string_view parent, std::string_view key) {
  return parent.empty() ? std::string(key) : fmt::format("{}.{}", parent, key);
}

std::string ElementPath(std::string_view parent, size_t index) {
  return fmt::format("{}[{}]", parent, index);
}

}  // namespace fdm::daemon
