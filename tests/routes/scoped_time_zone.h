// ScopedTimeZone: sets the process's TZ for one test and restores it. Set it before any thread
// that reads the time zone starts (the server's), since setenv is not thread-safe.
#pragma once

#include <cstdlib>
#include <optional>
#include <string>

namespace fdm::routes::testing {

class ScopedTimeZone {
 public:
  explicit ScopedTimeZone(const char* tz) {
    if (const char* old = std::getenv("TZ")) old_ = old;
    ::setenv("TZ", tz, 1);
  }
  ~ScopedTimeZone() {
    if (old_) {
      ::setenv("TZ", old_->c_str(), 1);
    } else {
      ::unsetenv("TZ");
    }
  }
  ScopedTimeZone(const ScopedTimeZone&) = delete;
  ScopedTimeZone& operator=(const ScopedTimeZone&) = delete;

 private:
  std::optional<std::string> old_;
};

}  // namespace fdm::routes::testing
