// Times in the API: ISO 8601 (RFC 3339) text with a zone in requests, UTC with milliseconds in
// responses, and the queue policy's "next such local time" for a job submitted without one.
// Internally every time is milliseconds since the Unix epoch (UTC).
//
// Thread-safety: reentrant; NextLocalTimeOfDay reads the process's time zone (TZ).
#pragma once

#include <chrono>
#include <cstdint>
#include <string>
#include <string_view>

#include "fdm/common/result.h"

namespace fdm::routes {

// "YYYY-MM-DDTHH:MM:SS" with an optional fraction of 1 to 9 digits (kept to the millisecond,
// rounded down) and a zone, "Z" or "+HH:MM" / "-HH:MM": "2026-12-17T02:00:00+01:00",
// "2026-12-17T01:00:00.250Z". Years 1970 to 9999. DataError naming the text and its first fault
// (a missing zone, a day the month does not have, a field out of range).
Result<int64_t> ParseIsoTime(std::string_view text);

// "2026-12-17T01:00:00.000Z": always UTC, always milliseconds, so clients compare the text too.
std::string FormatIsoTimeUtc(int64_t unix_ms);

// The first instant at or after `now_unix_ms` when the local clock (the process's time zone)
// reads `time_of_day` after midnight, seconds 0. A time a daylight-saving change skips that day
// becomes the time the clock shows after the change (mktime's rule). REQUIRES: time_of_day in
// [0, 24h).
int64_t NextLocalTimeOfDay(int64_t now_unix_ms, std::chrono::minutes time_of_day);

}  // namespace fdm::routes
