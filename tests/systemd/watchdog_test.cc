// The watchdog request as systemd passes it: WATCHDOG_USEC and WATCHDOG_PID in the environment.
#include "fdm/systemd/watchdog.h"

#include <unistd.h>

#include <cstdlib>
#include <string>

#include <gtest/gtest.h>

#include "fails_with.h"

namespace {

using fdm::StatusCode;
using fdm::test_support::FailsWith;
using std::chrono::microseconds;
namespace sd = fdm::systemd;

// Sets the two variables (nullptr: unset) for the test's life.
class WatchdogEnv {
 public:
  WatchdogEnv(const char* usec, const char* pid) {
    Set("WATCHDOG_USEC", usec);
    Set("WATCHDOG_PID", pid);
  }
  ~WatchdogEnv() {
    ::unsetenv("WATCHDOG_USEC");
    ::unsetenv("WATCHDOG_PID");
  }
  WatchdogEnv(const WatchdogEnv&) = delete;
  WatchdogEnv& operator=(const WatchdogEnv&) = delete;

 private:
  static void Set(const char* name, const char* value) {
    if (value) {
      ::setenv(name, value, 1);
    } else {
      ::unsetenv(name);
    }
  }
};

const std::string kOwnPid = std::to_string(::getpid());

TEST(WatchdogTest, NoneWhenTheManagerAskedForNone) {
  WatchdogEnv env(nullptr, nullptr);
  auto r = sd::RequestedWatchdog();
  ASSERT_TRUE(r.has_value()) << r.error().message();
  EXPECT_FALSE(r->has_value());
}

TEST(WatchdogTest, PingsAtHalfTheTimeoutAskedOfThisProcess) {
  WatchdogEnv env("30000000", kOwnPid.c_str());  // WatchdogSec=30
  auto r = sd::RequestedWatchdog();
  ASSERT_TRUE(r.has_value()) << r.error().message();
  ASSERT_TRUE(r->has_value());
  EXPECT_EQ((*r)->timeout, microseconds(30'000'000));
  EXPECT_EQ((*r)->ping_interval, microseconds(15'000'000));
}

TEST(WatchdogTest, WithoutAPidTheRequestIsThisProcesss) {
  WatchdogEnv env("5000001", nullptr);
  auto r = sd::RequestedWatchdog();
  ASSERT_TRUE(r.has_value()) << r.error().message();
  ASSERT_TRUE(r->has_value());
  EXPECT_EQ((*r)->timeout, microseconds(5'000'001));
  EXPECT_EQ((*r)->ping_interval, microseconds(2'500'000));
}

TEST(WatchdogTest, ARequestOfAnotherProcessIsNotThisOnes) {
  const std::string other = std::to_string(::getpid() + 1);
  WatchdogEnv env("30000000", other.c_str());
  auto r = sd::RequestedWatchdog();
  ASSERT_TRUE(r.has_value()) << r.error().message();
  EXPECT_FALSE(r->has_value());
}

TEST(WatchdogTest, MalformedValuesAreNamed) {
  {
    WatchdogEnv env("thirty", kOwnPid.c_str());
    EXPECT_TRUE(
        FailsWith(sd::RequestedWatchdog(), StatusCode::kDataError, "WATCHDOG_USEC='thirty'"));
  }
  {
    WatchdogEnv env("0", kOwnPid.c_str());
    EXPECT_TRUE(FailsWith(sd::RequestedWatchdog(), StatusCode::kDataError, "WATCHDOG_USEC='0'"));
  }
  {
    WatchdogEnv env("30000000", "me");
    EXPECT_TRUE(FailsWith(sd::RequestedWatchdog(), StatusCode::kDataError, "WATCHDOG_PID='me'"));
  }
}

}  // namespace
