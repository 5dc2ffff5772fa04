#include "start_time.h"

#include <time.h>

#include <chrono>
#include <cmath>

#include <fmt/format.h>

namespace fdm::cli {
namespace {

constexpr std::string_view kForms =
    "give HH:MM (the next such local time), YYYY-MM-DDTHH:MM[:SS] (local time), the same with a "
    "zone (Z or +HH:MM), or 'now'";

// The fields of a date and time as written, before they are checked.
struct Civil {
  int year = 0, month = 0, day = 0, hour = 0, minute = 0, second = 0;
};

// Reads exactly `n` digits at `pos` and moves past them.
std::optional<int> Digits(std::string_view text, size_t& pos, size_t n) {
  if (pos + n > text.size()) return std::nullopt;
  int value = 0;
  for (size_t i = pos; i < pos + n; ++i) {
    if (text[i] < '0' || text[i] > '9') return std::nullopt;
    value = value * 10 + (text[i] - '0');
  }
  pos += n;
  return value;
}

bool Take(std::string_view text, size_t& pos, std::string_view chars) {
  if (pos < text.size() && chars.find(text[pos]) != std::string_view::npos) {
    ++pos;
    return true;
  }
  return false;
}

// HH:MM[:SS] at `pos`.
bool ReadClock(std::string_view text, size_t& pos, Civil& c) {
  const auto h = Digits(text, pos, 2);
  if (!h || !Take(text, pos, ":")) return false;
  const auto m = Digits(text, pos, 2);
  if (!m) return false;
  c.hour = *h;
  c.minute = *m;
  if (Take(text, pos, ":")) {
    const auto s = Digits(text, pos, 2);
    if (!s) return false;
    c.second = *s;
  }
  return true;
}

int64_t DaysFromCivil(const Civil& c) {
  using namespace std::chrono;
  return sys_days(year_month_day(year(c.year), month(static_cast<unsigned>(c.month)),
                                 day(static_cast<unsigned>(c.day))))
      .time_since_epoch()
      .count();
}

// The first fault of the fields' ranges, or "".
std::string RangeFault(const Civil& c, bool with_date) {
  if (with_date) {
    using namespace std::chrono;
    if (c.year < 1970 || c.year > 9999)
      return fmt::format("the year {} is not 1970 to 9999", c.year);
    if (c.month < 1 || c.month > 12) return fmt::format("the month {} is not 1 to 12", c.month);
    const year_month_day ymd(year(c.year), month(static_cast<unsigned>(c.month)),
                             day(static_cast<unsigned>(c.day)));
    if (c.day < 1 || !ymd.ok()) {
      return fmt::format("{:04}-{:02} has no day {}", c.year, c.month, c.day);
    }
  }
  if (c.hour > 23) return fmt::format("the hour {} is not 0 to 23", c.hour);
  if (c.minute > 59) return fmt::format("the minute {} is not 0 to 59", c.minute);
  if (c.second > 59) return fmt::format("the second {} is not 0 to 59", c.second);
  return "";
}

// The instant the local clock reads `c` (mktime: a skipped time moves past the change).
int64_t LocalToUnixMs(const Civil& c) {
  struct tm t {};
  t.tm_year = c.year - 1900;
  t.tm_mon = c.month - 1;
  t.tm_mday = c.day;
  t.tm_hour = c.hour;
  t.tm_min = c.minute;
  t.tm_sec = c.second;
  t.tm_isdst = -1;
  return static_cast<int64_t>(mktime(&t)) * 1000;
}

struct tm LocalTm(int64_t unix_ms) {
  const time_t s = static_cast<time_t>(unix_ms >= 0 ? unix_ms / 1000 : (unix_ms - 999) / 1000);
  struct tm t {};
  localtime_r(&s, &t);
  return t;
}

}  // namespace

Result<std::optional<int64_t>> ParseStartTime(std::string_view flag, std::string_view text,
                                              int64_t now_unix_ms) {
  if (text == "now") return std::optional<int64_t>();
  auto fault = [&](std::string_view what) {
    const std::string why = what.empty() ? "" : fmt::format(" ({})", what);
    return Status::InvalidArgument(
        fmt::format("--{}: '{}' is not a start time{}: {}", flag, text, why, kForms));
  };
  Civil c;
  size_t pos = 0;
  if (text.size() <= 8 && text.find('-') == std::string_view::npos) {
    // HH:MM[:SS]: the next time the local clock reads it.
    if (!ReadClock(text, pos, c) || pos != text.size()) return fault("");
    if (std::string f = RangeFault(c, false); !f.empty()) return fault(f);
    const struct tm today = LocalTm(now_unix_ms);
    c.year = today.tm_year + 1900;
    c.month = today.tm_mon + 1;
    c.day = today.tm_mday;
    int64_t at = LocalToUnixMs(c);
    if (at < now_unix_ms) {
      ++c.day;  // mktime carries the day into the next month or year
      at = LocalToUnixMs(c);
    }
    return std::optional<int64_t>(at);
  }
  const auto y = Digits(text, pos, 4);
  if (!y || !Take(text, pos, "-")) return fault("expected YYYY-MM-DD");
  const auto mo = Digits(text, pos, 2);
  if (!mo || !Take(text, pos, "-")) return fault("expected YYYY-MM-DD");
  const auto d = Digits(text, pos, 2);
  if (!d) return fault("expected YYYY-MM-DD");
  c.year = *y;
  c.month = *mo;
  c.day = *d;
  if (!Take(text, pos, "Tt ") || !ReadClock(text, pos, c)) {
    return fault("expected the time of day after the date, THH:MM");
  }
  if (std::string f = RangeFault(c, true); !f.empty()) return fault(f);
  if (pos == text.size()) return std::optional<int64_t>(LocalToUnixMs(c));

  // A zone: Z, or +HH:MM / -HH:MM.
  int offset_min = 0;
  if (!Take(text, pos, "Zz")) {
    const bool minus = pos < text.size() && text[pos] == '-';
    if (!Take(text, pos, "+-")) return fault("expected Z or +HH:MM after the time");
    const auto oh = Digits(text, pos, 2);
    if (!oh || !Take(text, pos, ":")) return fault("expected the zone as +HH:MM");
    const auto om = Digits(text, pos, 2);
    if (!om || *oh > 23 || *om > 59) return fault("expected the zone as +HH:MM");
    offset_min = (minus ? -1 : 1) * (*oh * 60 + *om);
  }
  if (pos != text.size()) return fault(fmt::format("unexpected '{}' at the end", text.substr(pos)));
  const int64_t seconds = DaysFromCivil(c) * 86'400 + c.hour * 3600 + c.minute * 60 + c.second -
                          int64_t{offset_min} * 60;
  return std::optional<int64_t>(seconds * 1000);
}

std::string FormatUtc(int64_t unix_ms) {
  using namespace std::chrono;
  const sys_time<milliseconds> t{milliseconds(unix_ms)};
  const sys_days day = floor<days>(t);
  const year_month_day ymd(day);
  const int64_t ms_of_day = (t - day).count();
  return fmt::format("{:04}-{:02}-{:02}T{:02}:{:02}:{:02}.{:03}Z", static_cast<int>(ymd.year()),
                     static_cast<unsigned>(ymd.month()), static_cast<unsigned>(ymd.day()),
                     ms_of_day / 3'600'000, ms_of_day / 60'000 % 60, ms_of_day / 1000 % 60,
                     ms_of_day % 1000);
}

std::string FormatLocal(int64_t unix_ms) {
  const struct tm t = LocalTm(unix_ms);
  return fmt::format("{:04}-{:02}-{:02} {:02}:{:02}:{:02}", t.tm_year + 1900, t.tm_mon + 1,
                     t.tm_mday, t.tm_hour, t.tm_min, t.tm_sec);
}

std::string FormatClock(int64_t unix_ms, int64_t now_unix_ms) {
  const struct tm t = LocalTm(unix_ms);
  const struct tm now = LocalTm(now_unix_ms);
  if (t.tm_year == now.tm_year && t.tm_yday == now.tm_yday) {
    return fmt::format("{:02}:{:02}:{:02}", t.tm_hour, t.tm_min, t.tm_sec);
  }
  return fmt::format("{:04}-{:02}-{:02} {:02}:{:02}", t.tm_year + 1900, t.tm_mon + 1, t.tm_mday,
                     t.tm_hour, t.tm_min);
}

std::string FormatDurationS(double seconds) {
  if (!(seconds > 0)) seconds = 0;  // negative and NaN
  seconds = std::min(seconds, 99999.0 * 3600);
  const long long s = std::llround(seconds);
  return fmt::format("{}:{:02}:{:02}", s / 3600, (s / 60) % 60, s % 60);
}

int64_t NowUnixMs() {
  using namespace std::chrono;
  return duration_cast<milliseconds>(system_clock::now().time_since_epoch()).count();
}

}  // namespace fdm::cli
