#include "fdm/routes/iso_time.h"

#include <time.h>

#include <cassert>
#include <optional>

#include <fmt/format.h>

namespace fdm::routes {
namespace {

constexpr int64_t kMsPerDay = 86'400'000;
constexpr std::string_view kForm =
    "an ISO 8601 time with a zone, such as 2026-12-17T02:00:00+01:00 or 2026-12-17T01:00:00Z";

// The `n` decimal digits of `text` at `pos` as a number, if they are all digits.
std::optional<int> Digits(std::string_view text, size_t pos, size_t n) {
  if (pos + n > text.size()) return std::nullopt;
  int value = 0;
  for (size_t i = pos; i < pos + n; ++i) {
    if (text[i] < '0' || text[i] > '9') return std::nullopt;
    value = value * 10 + (text[i] - '0');
  }
  return value;
}

int64_t DaysFromCivil(int y, unsigned m, unsigned d) {
  using namespace std::chrono;
  return sys_days(year_month_day(year(y), month(m), day(d))).time_since_epoch().count();
}

Status Fault(std::string_view text, std::string_view what) {
  return Status::DataError(fmt::format("'{}' is not {}: {}", text, kForm, what));
}

}  // namespace

Result<int64_t> ParseIsoTime(std::string_view text) {
  // YYYY-MM-DDTHH:MM:SS: the fields, their separators after them, and their ranges.
  struct Field {
    std::string_view name;
    size_t pos, digits;
    char after, after_alt;
    int min, max;
  };
  constexpr Field kFields[] = {
      {"year", 0, 4, '-', '-', 1970, 9999}, {"month", 5, 2, '-', '-', 1, 12},
      {"day", 8, 2, 'T', 't', 1, 31},       {"hour", 11, 2, ':', ':', 0, 23},
      {"minute", 14, 2, ':', ':', 0, 59},   {"second", 17, 2, '\0', '\0', 0, 59},
  };
  int v[6] = {};
  for (size_t i = 0; i < std::size(kFields); ++i) {
    const Field& f = kFields[i];
    const std::optional<int> n = Digits(text, f.pos, f.digits);
    if (!n)
      return Fault(text,
                   fmt::format("expected {} digits of the {} at byte {}", f.digits, f.name, f.pos));
    if (*n < f.min || *n > f.max) {
      return Fault(text, fmt::format("the {} {} is not {} to {}", f.name, *n, f.min, f.max));
    }
    v[i] = *n;
    const size_t sep = f.pos + f.digits;
    if (f.after != '\0' &&
        (sep >= text.size() || (text[sep] != f.after && text[sep] != f.after_alt))) {
      return Fault(text, fmt::format("expected '{}' at byte {}", f.after, sep));
    }
  }
  using namespace std::chrono;
  const year_month_day date{year(v[0]), month(static_cast<unsigned>(v[1])),
                            day(static_cast<unsigned>(v[2]))};
  if (!date.ok()) {
    return Fault(text, fmt::format("{:04}-{:02} has no day {}", v[0], v[1], v[2]));
  }

  size_t pos = 19;
  int64_t millis = 0;
  if (pos < text.size() && text[pos] == '.') {
    ++pos;
    const size_t start = pos;
    while (pos < text.size() && text[pos] >= '0' && text[pos] <= '9') {
      if (pos - start < 3) millis = millis * 10 + (text[pos] - '0');
      ++pos;
    }
    const size_t digits = pos - start;
    if (digits == 0 || digits > 9) {
      return Fault(text, fmt::format("a fraction of a second has 1 to 9 digits, not {}", digits));
    }
    for (size_t k = digits; k < 3; ++k) millis *= 10;
  }

  int64_t offset_minutes = 0;
  if (pos >= text.size()) {
    return Fault(text, "it has no zone: add Z (UTC) or the offset from UTC, such as +01:00");
  }
  if (text[pos] == 'Z' || text[pos] == 'z') {
    ++pos;
  } else if (text[pos] == '+' || text[pos] == '-') {
    const int sign = text[pos] == '-' ? -1 : 1;
    const std::optional<int> hh = Digits(text, pos + 1, 2);
    const std::optional<int> mm = Digits(text, pos + 4, 2);
    if (!hh || !mm || text[pos + 3] != ':') {
      return Fault(text, fmt::format("the zone offset at byte {} is not +HH:MM or -HH:MM", pos));
    }
    if (*hh > 23 || *mm > 59) {
      return Fault(text, fmt::format("the zone offset {} is out of range", text.substr(pos, 6)));
    }
    offset_minutes = sign * (*hh * 60 + *mm);
    pos += 6;
  } else {
    return Fault(text, fmt::format("expected the zone (Z, +HH:MM or -HH:MM) at byte {}", pos));
  }
  if (pos != text.size()) {
    return Fault(text, fmt::format("unexpected text after the zone at byte {}", pos));
  }
  const int64_t local_ms =
      DaysFromCivil(v[0], static_cast<unsigned>(v[1]), static_cast<unsigned>(v[2])) * kMsPerDay +
      ((v[3] * 60 + v[4]) * 60 + v[5]) * int64_t{1000} + millis;
  return local_ms - offset_minutes * 60'000;
}

std::string FormatIsoTimeUtc(int64_t unix_ms) {
  using namespace std::chrono;
  int64_t days = unix_ms / kMsPerDay;
  int64_t rest = unix_ms % kMsPerDay;
  if (rest < 0) {
    rest += kMsPerDay;
    --days;
  }
  const year_month_day date{sys_days(std::chrono::days(days))};
  const int64_t seconds = rest / 1000;
  return fmt::format("{:04}-{:02}-{:02}T{:02}:{:02}:{:02}.{:03}Z", static_cast<int>(date.year()),
                     static_cast<unsigned>(date.month()), static_cast<unsigned>(date.day()),
                     seconds / 3600, seconds / 60 % 60, seconds % 60, rest % 1000);
}

int64_t NextLocalTimeOfDay(int64_t now_unix_ms, std::chrono::minutes time_of_day) {
  assert(time_of_day.count() >= 0 && time_of_day.count() < 24 * 60);
  ::tzset();  // localtime_r need not read TZ itself
  const time_t now_s =
      static_cast<time_t>(now_unix_ms >= 0 ? now_unix_ms / 1000 : (now_unix_ms - 999) / 1000);
  for (int day_ahead = 0; day_ahead < 3; ++day_ahead) {
    tm local{};
    ::localtime_r(&now_s, &local);
    local.tm_mday += day_ahead;
    local.tm_hour = static_cast<int>(time_of_day.count() / 60);
    local.tm_min = static_cast<int>(time_of_day.count() % 60);
    local.tm_sec = 0;
    local.tm_isdst = -1;  // whatever the zone says on that day
    const time_t at = ::mktime(&local);
    if (at != static_cast<time_t>(-1) && int64_t{at} * 1000 >= now_unix_ms) {
      return int64_t{at} * 1000;
    }
  }
  return now_unix_ms;  // unreachable: a day ahead always has the time (or the one after it)
}

}  // namespace fdm::routes
