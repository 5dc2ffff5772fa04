// The API's times: ISO 8601 with a zone in, UTC with milliseconds out, the next local time of day.
#include "fdm/routes/iso_time.h"

#include <string>

#include <gtest/gtest.h>

#include "scoped_time_zone.h"

namespace fdm::routes {
namespace {

constexpr int64_t k2026 = 1'767'225'600'000;  // 2026-01-01T00:00:00Z

TEST(IsoTimeTest, ParsesZonesAndFractions) {
  EXPECT_EQ(ParseIsoTime("2026-01-01T00:00:00Z").value(), k2026);
  EXPECT_EQ(ParseIsoTime("2026-01-01t00:00:00z").value(), k2026);
  EXPECT_EQ(ParseIsoTime("2026-01-01T01:00:00+01:00").value(), k2026);
  EXPECT_EQ(ParseIsoTime("2025-12-31T19:30:00-04:30").value(), k2026);
  EXPECT_EQ(ParseIsoTime("2026-01-01T00:00:00.5Z").value(), k2026 + 500);
  EXPECT_EQ(ParseIsoTime("2026-01-01T00:00:00.123456789Z").value(), k2026 + 123);
  EXPECT_EQ(ParseIsoTime("2026-12-17T02:00:00+01:00").value(), 1'797'469'200'000);
  EXPECT_EQ(ParseIsoTime("2028-02-29T00:00:00Z").value(), 1'835'395'200'000);  // a leap day
  EXPECT_EQ(ParseIsoTime("1970-01-01T00:00:00Z").value(), 0);
}

TEST(IsoTimeTest, RefusalsNameTheFault) {
  const std::pair<const char*, const char*> cases[] = {
      {"2026-01-01T00:00:00", "no zone"},
      {"2026-01-01 00:00:00Z", "expected 'T' at byte 10"},
      {"2026-13-01T00:00:00Z", "the month 13 is not 1 to 12"},
      {"2026-02-29T00:00:00Z", "2026-02 has no day 29"},
      {"2026-01-01T24:00:00Z", "the hour 24"},
      {"2026-01-01T00:00:60Z", "the second 60"},
      {"2026-01-01T00:00:00+0100", "not +HH:MM"},
      {"2026-01-01T00:00:00+25:00", "out of range"},
      {"2026-01-01T00:00:00.Z", "1 to 9 digits, not 0"},
      {"2026-01-01T00:00:00.1234567890Z", "1 to 9 digits, not 10"},
      {"2026-01-01T00:00:00Zjunk", "after the zone"},
      {"1969-12-31T23:59:59Z", "the year 1969"},
      {"26-01-01T00:00:00Z", "digits of the year"},
      {"", "digits of the year"},
      {"tomorrow", "digits of the year"},
  };
  for (const auto& [text, fault] : cases) {
    Result<int64_t> r = ParseIsoTime(text);
    ASSERT_FALSE(r) << text;
    EXPECT_EQ(r.error().code(), StatusCode::kDataError);
    EXPECT_NE(r.error().message().find(fault), std::string::npos) << r.error().message();
    EXPECT_NE(r.error().message().find(std::string("'") + text + "'"), std::string::npos);
  }
}

TEST(IsoTimeTest, FormatsUtcWithMillisecondsAndReadsBack) {
  EXPECT_EQ(FormatIsoTimeUtc(k2026), "2026-01-01T00:00:00.000Z");
  EXPECT_EQ(FormatIsoTimeUtc(1'797'469'200'250), "2026-12-17T01:00:00.250Z");
  EXPECT_EQ(FormatIsoTimeUtc(0), "1970-01-01T00:00:00.000Z");
  EXPECT_EQ(FormatIsoTimeUtc(-1), "1969-12-31T23:59:59.999Z");
  for (int64_t t = k2026; t < k2026 + 400LL * 86'400'000; t += 86'400'000 / 7 + 13) {
    EXPECT_EQ(ParseIsoTime(FormatIsoTimeUtc(t)).value(), t);
  }
}

TEST(IsoTimeTest, NextLocalTimeOfDayFollowsTheZone) {
  using std::chrono::minutes;
  {
    const testing::ScopedTimeZone utc("UTC0");
    EXPECT_EQ(NextLocalTimeOfDay(k2026, minutes(120)), k2026 + 2 * 3'600'000);
    EXPECT_EQ(NextLocalTimeOfDay(k2026, minutes(0)), k2026) << "now is the time";
    EXPECT_EQ(NextLocalTimeOfDay(k2026 + 1, minutes(0)), k2026 + 86'400'000);
  }
  {
    const testing::ScopedTimeZone paris("CET-1CEST,M3.5.0,M10.5.0/3");
    // 00:00Z is 01:00 in winter: 02:00 is an hour on; 00:30 is tomorrow's, at 23:30Z.
    EXPECT_EQ(NextLocalTimeOfDay(k2026, minutes(120)), k2026 + 3'600'000);
    EXPECT_EQ(NextLocalTimeOfDay(k2026, minutes(30)), k2026 + 23 * 3'600'000 + 30 * 60'000);
    // 2026-07-01T00:00Z is 02:00 in summer (UTC+2): 02:00 is now.
    const int64_t july = ParseIsoTime("2026-07-01T00:00:00Z").value();
    EXPECT_EQ(NextLocalTimeOfDay(july, minutes(120)), july);
    // 2026-03-29 skips 02:00-03:00: 02:30 that day is 03:30 summer time, 01:30Z.
    const int64_t before_change = ParseIsoTime("2026-03-29T00:00:00Z").value();
    EXPECT_EQ(NextLocalTimeOfDay(before_change, minutes(150)),
              ParseIsoTime("2026-03-29T01:30:00Z").value());
  }
}

}  // namespace
}  // namespace fdm::routes
