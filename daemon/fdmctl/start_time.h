// Times on fdmctl's command line and in its output. A job's start time (--not-before) is given
// the way people say it and sent the way the API takes it (ISO 8601 UTC):
//
//   "02:00"                      the next time the local clock reads 02:00 (today or tomorrow)
//   "2026-12-17T02:00"           that local time ("2026-12-17 02:00" and ":SS" also do)
//   "2026-12-17T02:00:00+01:00"  with a zone ("Z" or +HH:MM / -HH:MM), as is
//   "now"                        no start time: the job may start at once (overrides fdmd's
//                                queue.default_not_before_local)
//
// Local times use the process's time zone (TZ); a local time a daylight-saving change skips
// becomes the time the clock shows after the change (mktime's rule). Times are milliseconds since
// the Unix epoch (UTC).
//
// Thread-safety: reentrant (localtime_r, mktime).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "fdm/common/result.h"

namespace fdm::cli {

// The start time `text` means at `now_unix_ms`; nullopt for "now". InvalidArgument naming `flag`
// and the forms for anything else (a field out of range, a day the month does not have, a year
// before 1970 or after 9999).
Result<std::optional<int64_t>> ParseStartTime(std::string_view flag, std::string_view text,
                                              int64_t now_unix_ms);

// "2026-12-17T01:00:00.000Z": the API's form.
std::string FormatUtc(int64_t unix_ms);

// "2026-12-17 02:00:00" in local time.
std::string FormatLocal(int64_t unix_ms);

// A clock time for output, as short as is clear from `now_unix_ms`: "02:00:00" on the same local
// day, else "2026-12-17 02:00".
std::string FormatClock(int64_t unix_ms, int64_t now_unix_ms);

// Seconds as "h:mm:ss" (negative counts as 0; at most 99999 hours are shown as such).
std::string FormatDurationS(double seconds);

// Milliseconds since the Unix epoch now (the system clock).
int64_t NowUnixMs();

}  // namespace fdm::cli
