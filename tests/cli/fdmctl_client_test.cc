// fdmctl as fdmd's client, the parts that need no daemon: start times, progress lines, what a
// job waits for, and the API's answers as Status codes and exit codes (the commands themselves
// run against a real fdmd in fdmctl_daemon_test.sh).
#include <gtest/gtest.h>
#include <time.h>

#include <cmath>
#include <cstdlib>
#include <string>

#include <fmt/format.h>

#include "daemon_client.h"
#include "job_text.h"
#include "progress_bar.h"
#include "start_time.h"

namespace fdm::cli {
namespace {

using nlohmann::json;

constexpr int64_t kMinute = 60'000;
constexpr int64_t kHour = 60 * kMinute;
// 2026-12-17T00:00:00Z.
constexpr int64_t kDec17 = 1797465600000;

// Sets TZ for one test and restores the process's zone after it.
class ZoneTest : public ::testing::Test {
 protected:
  void UseZone(const char* tz) {
    ::setenv("TZ", tz, 1);
    ::tzset();
  }
  void TearDown() override {
    if (old_) {
      ::setenv("TZ", old_->c_str(), 1);
    } else {
      ::unsetenv("TZ");
    }
    ::tzset();
  }

 private:
  std::optional<std::string> old_ =
      std::getenv("TZ") ? std::optional<std::string>(std::getenv("TZ")) : std::nullopt;
};

int64_t StartOr(std::string_view text, int64_t now, int64_t fallback = -1) {
  Result<std::optional<int64_t>> at = ParseStartTime("not-before", text, now);
  if (!at) {
    ADD_FAILURE() << text << ": " << at.error().message();
    return fallback;
  }
  return at->value_or(fallback);
}

TEST_F(ZoneTest, ClockTimeIsTheNextSuchLocalTime) {
  UseZone("UTC0");
  EXPECT_EQ(StartOr("02:00", kDec17 + kHour), kDec17 + 2 * kHour);       // later today
  EXPECT_EQ(StartOr("02:00", kDec17 + 3 * kHour), kDec17 + 26 * kHour);  // tomorrow
  EXPECT_EQ(StartOr("02:00", kDec17 + 2 * kHour), kDec17 + 2 * kHour);   // now counts
  EXPECT_EQ(StartOr("23:59:30", kDec17), kDec17 + 23 * kHour + 59 * kMinute + 30'000);
  // At the end of a month and a year the day carries over.
  EXPECT_EQ(FormatUtc(StartOr("01:00", kDec17 + 14 * 24 * kHour + 2 * kHour)),
            "2027-01-01T01:00:00.000Z");
}

TEST_F(ZoneTest, LocalDateTimeUsesTheZone) {
  UseZone("CET-1CEST,M3.5.0,M10.5.0/3");  // a POSIX zone: needs no tzdata
  EXPECT_EQ(FormatUtc(StartOr("2026-12-17T02:00", 0)), "2026-12-17T01:00:00.000Z");
  EXPECT_EQ(FormatUtc(StartOr("2026-12-17 02:00:30", 0)), "2026-12-17T01:00:30.000Z");
  EXPECT_EQ(FormatUtc(StartOr("2026-07-01T02:00", 0)), "2026-07-01T00:00:00.000Z");  // summer
  // 02:30 does not exist on 2026-03-29; mktime moves it past the change, to 03:30 CEST.
  EXPECT_EQ(FormatUtc(StartOr("2026-03-29T02:30", 0)), "2026-03-29T01:30:00.000Z");
  EXPECT_EQ(FormatLocal(kDec17), "2026-12-17 01:00:00");
}

TEST_F(ZoneTest, TimeWithAZoneIgnoresTheLocalZone) {
  UseZone("CET-1CEST,M3.5.0,M10.5.0/3");
  EXPECT_EQ(StartOr("2026-12-17T02:00:00+01:00", 0), kDec17 + kHour);
  EXPECT_EQ(StartOr("2026-12-17T02:00Z", 0), kDec17 + 2 * kHour);
  EXPECT_EQ(StartOr("2026-12-16T20:30-05:30", 0), kDec17 + 2 * kHour);
  Result<std::optional<int64_t>> now = ParseStartTime("not-before", "now", kDec17);
  ASSERT_TRUE(now);
  EXPECT_FALSE(now->has_value());
}

TEST(StartTime, BadTimesNameTheFlagTheTextAndTheFault) {
  for (const char* bad :
       {"25:00", "2:00", "12:60", "tomorrow", "2026-02-30T00:00", "2026-13-01T00:00",
        "1969-12-31T23:59Z", "2026-12-17", "2026-12-17T02", "2026-12-17T02:00+1",
        "2026-12-17T02:00+01:00x", "2026-12-17T02:00:61", ""}) {
    Result<std::optional<int64_t>> at = ParseStartTime("not-before", bad, kDec17);
    ASSERT_FALSE(at) << bad;
    EXPECT_EQ(at.error().code(), StatusCode::kInvalidArgument);
    EXPECT_NE(at.error().message().find("--not-before: '" + std::string(bad) + "'"),
              std::string::npos)
        << at.error().message();
  }
  EXPECT_NE(ParseStartTime("x", "2026-02-30T00:00", 0).error().message().find("has no day 30"),
            std::string::npos);
}

TEST(StartTime, UtcAndDurationsFormat) {
  EXPECT_EQ(FormatUtc(0), "1970-01-01T00:00:00.000Z");
  EXPECT_EQ(FormatUtc(kDec17 + 1234), "2026-12-17T00:00:01.234Z");
  EXPECT_EQ(FormatDurationS(3599.6), "1:00:00");
  EXPECT_EQ(FormatDurationS(59), "0:00:59");
  EXPECT_EQ(FormatDurationS(-5), "0:00:00");
  EXPECT_EQ(FormatDurationS(std::nan("")), "0:00:00");
}

BuildProgress Half() {
  BuildProgress p;
  p.commands_executed = 3658;
  p.commands_total = 7316;
  p.z_step = 60;
  p.z_steps = 121;
  p.elapsed_s = 2.4;
  p.remaining_s = 1769;
  p.finish_by_unix_ms = kDec17 + 2 * kHour;
  return p;
}

TEST(ProgressBar, BarIsFullOnlyAtTheEnd) {
  EXPECT_EQ(Bar(0.5, 12), "[#####-----]");
  EXPECT_EQ(Bar(0.999, 12), "[#########-]");
  EXPECT_EQ(Bar(1.0, 12), "[##########]");
  EXPECT_EQ(Bar(-1, 5), "[---]");
  EXPECT_EQ(Bar(std::nan(""), 5), "[---]");
  EXPECT_EQ(Bar(0.5, 0), "[-]");
}

TEST_F(ZoneTest, ProgressLineShowsStepsCommandsAndEta) {
  UseZone("UTC0");
  const std::string wide = ProgressLine(Half(), kDec17, 200);
  EXPECT_EQ(wide,
            "[##########----------]  50%  z step 61 of 121  3658 of 7316 commands  0:00:02 "
            "elapsed  ETA 0:29:29 (by 02:00:00)");
  const std::string narrow = ProgressLine(Half(), kDec17, 74);
  EXPECT_LT(narrow.size(), 74u) << narrow;
  EXPECT_EQ(narrow, "[#####-----]  50% z 61/121 3658/7316 cmd 0:00:02 ETA 0:29:29 (02:00:00)");
  EXPECT_LT(ProgressLine(Half(), kDec17, 30).size(), 30u);
  EXPECT_EQ(ProgressWords(Half(), kDec17 - 24 * kHour),
            "50% (z step 61 of 121, 3658 of 7316 commands), 0:00:02 elapsed, 0:29:29 to go, done "
            "by 2026-12-17 02:00");
}

TEST(ProgressBar, ProgressComesFromAnEventOrAJob) {
  EXPECT_FALSE(ProgressFromJson(json(nullptr)));
  EXPECT_FALSE(ProgressFromJson(json{{"job", 1}}));
  const json event = {{"commands_executed", 15},
                      {"commands_total", 7315},
                      {"elapsed_s", 0.17},
                      {"finish_by_unix_ms", 1797458396032},
                      {"job", 1},
                      {"machine", "sim"},
                      {"remaining_s", 2499.0},
                      {"z_step", 0},
                      {"z_steps", 121}};
  const std::optional<BuildProgress> p = ProgressFromJson(event);
  ASSERT_TRUE(p);
  EXPECT_EQ(p->commands_executed, 15u);
  EXPECT_EQ(p->z_steps, 121u);
  EXPECT_EQ(p->finish_by_unix_ms, 1797458396032);
  // A machine still homing is at z step 1 of the program, never step 0.
  EXPECT_NE(ProgressWords(*p, 0).find("z step 1 of 121"), std::string::npos);
  // Wrong types are read as absent, never thrown.
  const std::optional<BuildProgress> odd =
      ProgressFromJson(json{{"commands_total", "many"}, {"commands_executed", -3}});
  ASSERT_TRUE(odd);
  EXPECT_EQ(odd->commands_total, 0u);
  EXPECT_EQ(Fraction(*odd), 0.0);
}

api::ClientResponse Answer(int status, const std::string& body) {
  api::ClientResponse r;
  r.status = status;
  r.body = body;
  return r;
}

TEST(DaemonClient, AnswersBecomeTheStatusOfTheExitTable) {
  const DaemonClient client("/nonexistent/fdmd.sock", "--socket");
  struct Case {
    int status;
    const char* code;
    StatusCode want;
    int exit;
  } cases[] = {
      {400, "bad_stl", StatusCode::kDataError, 65},
      {400, "unknown_part", StatusCode::kDataError, 65},
      {400, "bad_request", StatusCode::kInvalidArgument, 64},
      {400, "unknown_machine", StatusCode::kInvalidArgument, 64},
      {404, "not_found", StatusCode::kNotFound, 66},
      {409, "conflict", StatusCode::kFailedPrecondition, 1},
      {413, "payload_too_large", StatusCode::kOutOfRange, 65},
      {503, "unavailable", StatusCode::kUnavailable, 69},
      {500, "internal", StatusCode::kInternal, 1},
  };
  for (const Case& c : cases) {
    const Status s = StatusOfAnswer(Answer(
        c.status, json{{"error", {{"code", c.code}, {"message", "job 12 is done"}}}}.dump()));
    EXPECT_EQ(s.code(), c.want) << c.status << " " << c.code;
    EXPECT_EQ(s.message(), fmt::format("job 12 is done ({} {})", c.status, c.code));
    EXPECT_EQ(client.ExitCodeOf(s), c.exit) << c.status << " " << c.code;
  }
  // An answer without the error shape still says what happened.
  EXPECT_EQ(StatusOfAnswer(Answer(502, "<html>")).message(), "fdmd answered HTTP 502 (502 error)");
}

TEST(DaemonClient, NoDaemonSaysSoAndExits69) {
  DaemonClient client("/nonexistent/fdmd.sock", "$FDMD_SOCKET");
  Result<json> r = client.Get("/v1/status");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code(), StatusCode::kUnavailable);
  EXPECT_NE(r.error().message().find("fdmd is not running: no socket at /nonexistent/fdmd.sock"),
            std::string::npos)
      << r.error().message();
  EXPECT_NE(r.error().message().find("$FDMD_SOCKET"), std::string::npos);
  EXPECT_EQ(client.ExitCodeOf(r.error()), kExitUnavailable);
  EXPECT_FALSE(client.permission_denied());
}

TEST(DaemonClient, JobIdsArePositiveWholeNumbers) {
  ASSERT_TRUE(ParseJobId("12"));
  EXPECT_EQ(*ParseJobId("12"), 12);
  for (const char* bad : {"0", "-1", "+1", "1x", "", "j-12", "99999999999999999999"}) {
    EXPECT_FALSE(ParseJobId(bad)) << bad;
  }
}

TEST(DaemonClient, MembersOfTheWrongTypeAreFallbacks) {
  const json j = {{"s", "text"}, {"n", 3}, {"f", 2.5}, {"z", nullptr}};
  EXPECT_EQ(StringOf(j, "n", "x"), "x");
  EXPECT_EQ(IntOf(j, "s", 7), 7);
  EXPECT_EQ(IntOf(j, "n"), 3);
  EXPECT_EQ(NumberOf(j, "f"), 2.5);
  EXPECT_EQ(MemberOf(j, "z"), nullptr);
  EXPECT_EQ(StringOf(json::array(), "s"), "");
}

json Job(const std::string& state) {
  return {{"id", 12},
          {"name", "part"},
          {"state", state},
          {"machine", "sim"},
          {"not_before_unix_ms", nullptr},
          {"events", json::array({{{"id", 4}, {"reason", "filament out"}}})}};
}

json Machine(const std::string& activity, json job = nullptr) {
  return {{"name", "sim"},         {"link", "connected"},  {"activity", activity},
          {"job", std::move(job)}, {"plate_clear", false}, {"last_error", ""}};
}

TEST(JobText, ReadyJobSaysWhatItWaitsForAndWhatToDo) {
  const json plate = Machine("waiting for the plate to be confirmed clear");
  EXPECT_EQ(JobSituation(Job("ready"), &plate, kDec17),
            "ready, waiting for the plate of sim to be confirmed clear: fdmctl plate-clear sim");
  const json busy = Machine("printing", 3);
  EXPECT_EQ(JobSituation(Job("ready"), &busy, kDec17), "ready, waiting for sim, which holds job 3");
  json later = Job("ready");
  later["not_before_unix_ms"] = kDec17 + kHour;
  EXPECT_NE(JobSituation(later, &plate, kDec17).find("waiting for its start time"),
            std::string::npos);
  json lost = Machine("idle");
  lost["link"] = "lost";
  lost["last_error"] = "no frame from the machine for the link timeout";
  EXPECT_EQ(JobSituation(Job("ready"), &lost, kDec17),
            "ready, waiting for sim, whose link is lost: no frame from the machine for the link "
            "timeout");
  EXPECT_EQ(JobSituation(Job("queued"), nullptr, kDec17), "queued, waiting to be sliced");
}

TEST(JobText, StoppedJobsNameTheCommandThatMovesThemOn) {
  EXPECT_EQ(JobSituation(Job("paused"), nullptr, 0),
            "paused (filament out): fdmctl resume 12 goes on");
  EXPECT_NE(JobSituation(Job("interrupted"), nullptr, 0).find("fdmctl resume 12 rebuilds"),
            std::string::npos);
  const json pausing = Machine("pausing", 12);
  EXPECT_EQ(JobSituation(Job("printing"), &pausing, 0), "printing on sim (pausing)");
  EXPECT_EQ(EndLine(Job("failed")), "job 12 failed: filament out");
  EXPECT_TRUE(IsEndState("interrupted"));
  EXPECT_TRUE(IsEndState("deleted"));
  EXPECT_FALSE(IsEndState("paused"));
}

TEST_F(ZoneTest, EventLineShowsTheChangeTheReasonAndWho) {
  UseZone("UTC0");
  const json e = {{"at_unix_ms", kDec17 + kHour},
                  {"from", "queued"},
                  {"to", "slicing"},
                  {"reason", "slicing started"},
                  {"actor", "fdmd"}};
  EXPECT_EQ(EventLine(3, e, kDec17),
            "01:00:00  job 3  queued -> slicing      slicing started (fdmd)");
  const json first = {{"at_unix_ms", kDec17},
                      {"from", nullptr},
                      {"to", "queued"},
                      {"reason", "submitted"},
                      {"actor", "api"}};
  EXPECT_NE(EventLine(3, first, kDec17).find("-> queued"), std::string::npos);
}

}  // namespace
}  // namespace fdm::cli
