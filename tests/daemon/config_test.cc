// fdmd's configuration: the example parses, and each kind of mistake is named with its key path
// and line, all of them at once.
#include "fdm/daemon/config.h"

#include <gtest/gtest.h>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "fdm/common/atomic_file.h"
#include "temp_dir.h"

namespace fdm::daemon {
namespace {

using fdm::testing::TempDir;

constexpr std::string_view kGood = R"({
  // comments are allowed
  "state_directory": "state",
  "api": {"socket": "/run/fdmd/api.sock", "tcp_port": 8765, "token_file": "token"},
  "queue": {"require_plate_clear": false, "default_not_before_local": "02:30",
            "max_parts_mib": 64},
  "machines": [
    {"name": "p400", "device": "usb-serial:A6008isP", "profile": "p400-t12-270-70-raster",
     "envelope_mm": [406.4, 355.6, 406.4]},
    {"name": "sim.1", "device": "/dev/../dev/pts/3", "baud": 115200, "profile": "p",
     "envelope_mm": [200, 200, 150], "link": {"window_frames": 4, "heartbeat_ms": 100}}
  ]
})";

std::vector<std::string> Mistakes(std::string_view text) {
  ConfigCheck check = ParseConfig(text, "/etc/fdmd/fdmd.conf");
  EXPECT_EQ(check.config.has_value(), check.mistakes.empty());
  std::vector<std::string> out;
  for (const ConfigMistake& m : check.mistakes) out.push_back(m.Format("fdmd.conf"));
  return out;
}

// `text` is kGood with `from` replaced by `to`. REQUIRES: `from` is in kGood.
std::string Edited(std::string_view from, std::string_view to) {
  std::string text(kGood);
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

TEST(Config, AGoodFileGivesEveryValueWithRelativePathsResolved) {
  ConfigCheck check = ParseConfig(kGood, "/etc/fdmd/fdmd.conf");
  ASSERT_TRUE(check.config) << check.mistakes.front().Format("fdmd.conf");
  const Config& c = *check.config;
  EXPECT_EQ(c.state_directory, "/etc/fdmd/state");
  EXPECT_EQ(c.api.socket, "/run/fdmd/api.sock");
  EXPECT_EQ(c.api.tcp_port, 8765);
  EXPECT_EQ(c.api.token_file, "/etc/fdmd/token");
  EXPECT_FALSE(c.queue.require_plate_clear);
  EXPECT_EQ(c.queue.default_not_before, std::chrono::minutes(150));
  EXPECT_EQ(c.queue.max_parts_bytes, uint64_t{64} << 20);
  ASSERT_EQ(c.machines.size(), 2u);
  EXPECT_EQ(c.machines[0].baud, 250000u) << "the default rate";
  EXPECT_EQ(c.machines[0].link.window_frames, 32) << "the default link";
  EXPECT_EQ(c.machines[1].device, "/dev/pts/3");
  EXPECT_EQ(c.machines[1].link.window_frames, 4);
  EXPECT_EQ(c.machines[1].link.heartbeat, std::chrono::milliseconds(100));
  EXPECT_EQ(c.machines[1].envelope_mm[2], 150.0);
  EXPECT_EQ(c.FindMachine("sim.1"), &c.machines[1]);
  EXPECT_EQ(c.FindMachine("sim"), nullptr);
}

TEST(Config, EachMistakeNamesItsKeyAndLine) {
  struct Case {
    std::string text;
    std::string mistake;
  };
  const Case cases[] = {
      {Edited("\"baud\": 115200", "\"baud\": 12345"),
       "fdmd.conf:10: machines[1].baud: 12345 is not a supported rate"},
      {Edited("\"baud\": 115200", "\"baud\": \"fast\""),
       "fdmd.conf:10: machines[1].baud: must be a whole number of baud, found \"fast\""},
      {Edited("\"sim.1\"", "\"p400\""),
       "fdmd.conf:10: machines[1].name: 'p400' is already the name of machines[0]"},
      {Edited("\"sim.1\"", "\"../x\""), "fdmd.conf:10: machines[1].name: '../x' is not a machine"},
      {Edited("\"max_parts_mib\": 64", "\"max_parts_mib\": 64, \"colour\": 1"),
       "fdmd.conf:6: queue.colour: unknown key"},
      {Edited("\"/dev/../dev/pts/3\"", "\"pts/3\""),
       "fdmd.conf:10: machines[1].device: 'pts/3' must be an absolute device path"},
      {Edited("[200, 200, 150]", "[200, 200]"),
       "fdmd.conf:11: machines[1].envelope_mm: must be [x, y, z] in mm, found 2 values"},
      {Edited("[200, 200, 150]", "[200, 200, 0]"),
       "fdmd.conf:11: machines[1].envelope_mm[2]: 0 mm is outside (0, 5000] mm"},
      {Edited("\"heartbeat_ms\": 100", "\"heartbeat_ms\": 2000"),
       "fdmd.conf:11: machines[1].link.link_timeout_ms: 3000 ms must be more than twice "
       "heartbeat_ms"},
      {Edited("\"heartbeat_ms\": 100", "\"heartbeat_ms\": 1.5"),
       "fdmd.conf:11: machines[1].link.heartbeat_ms: 1.5 is not a whole number of ms"},
      {Edited("\"sim.1\"", "7"),
       "fdmd.conf:10: machines[1].name: must be a string, found an integer"},
      {Edited("[200, 200, 150]", "200.5"),
       "fdmd.conf:11: machines[1].envelope_mm: must be [x, y, z] in mm, found a number with a "
       "fraction"},
      {Edited("\"02:30\"", "\"2:30am\""),
       "fdmd.conf:5: queue.default_not_before_local: '2:30am' is not a time of day"},
      {Edited("false", "\"no\""),
       "fdmd.conf:5: queue.require_plate_clear: must be true or false, found \"no\""},
      {Edited(", \"tcp_port\": 8765", ""),
       "fdmd.conf:4: api.token_file: is only used with api.tcp_port, which is not set"},
      {Edited(", \"token_file\": \"token\"", ""),
       "fdmd.conf:4: api.tcp_port: needs api.token_file"},
      {Edited("8765", "0"), "fdmd.conf:4: api.tcp_port: 0 is outside 1 to 65535"},
      {Edited("\"/run/fdmd/api.sock\"", "\"/run/" + std::string(120, 's') + "\""),
       "bytes; a Unix socket path holds at most 107"},
      {Edited("\"state_directory\": \"state\",", ""), "fdmd.conf:1: missing key 'state_directory'"},
      {Edited("\"profile\": \"p\",", ""), "fdmd.conf:10: machines[1]: missing key 'profile'"},
      {Edited("\"name\": \"p400\",", "\"name\": \"p400\", \"name\": \"q\","),
       "fdmd.conf:8: machines[0].name: key given twice (first on line 8)"},
      {Edited("\"machines\": [", "\"machines\": [] , \"x\": ["),
       "fdmd.conf:7: machines: lists no machine"},
      {Edited("\"api\": {", "\"api\": {,"), "fdmd.conf:4: not valid JSON: syntax error"},
      {std::string("{\"state_directory\": \"\xff\"}"), "fdmd.conf: is not valid UTF-8 text"},
  };
  for (const Case& c : cases) {
    std::vector<std::string> found = Mistakes(c.text);
    bool named = false;
    for (const std::string& m : found) named = named || m.find(c.mistake) != std::string::npos;
    EXPECT_TRUE(named) << "wanted: " << c.mistake << "\ngot:\n"
                       << fmt::format("{}", fmt::join(found, "\n"));
  }
}

TEST(Config, EveryMistakeIsListedInTheOrderOfTheFile) {
  std::string text = Edited("\"baud\": 115200", "\"baud\": 12345");
  text = Edited("\"max_parts_mib\": 64", "\"max_parts_mib\": 0");
  text.replace(text.find("\"baud\": 115200"), 14, "\"baud\": 12345");
  std::vector<std::string> found = Mistakes(text);
  ASSERT_EQ(found.size(), 2u);
  EXPECT_NE(found[0].find("fdmd.conf:6: queue.max_parts_mib: 0 MiB is outside 1 to 4096 MiB"),
            std::string::npos)
      << found[0];
  EXPECT_NE(found[1].find("fdmd.conf:10: machines[1].baud"), std::string::npos) << found[1];
}

TEST(Config, LoadReadsBoundedAndReportsAllMistakesAsADataError) {
  TempDir dir;
  const std::string path = dir.File("fdmd.conf");
  ASSERT_TRUE(WriteFileAtomically(path, Edited("\"baud\": 115200", "\"baud\": 1")).ok());
  Result<Config> bad = LoadConfig(path);
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().code(), StatusCode::kDataError);
  EXPECT_EQ(bad.error().message().rfind(path + ":10: machines[1].baud: 1 is not", 0), 0u)
      << bad.error().message();

  ASSERT_TRUE(WriteFileAtomically(path, std::string(kConfigInputLimitBytes + 1, ' ')).ok());
  EXPECT_EQ(LoadConfig(path).error().code(), StatusCode::kOutOfRange);
  EXPECT_EQ(LoadConfig(dir.File("missing.conf")).error().code(), StatusCode::kNotFound);

  ASSERT_TRUE(WriteFileAtomically(path, kGood).ok());
  Result<Config> good = LoadConfig(path);
  ASSERT_TRUE(good) << good.error().message();
  EXPECT_EQ(good->state_directory, dir.File("state")) << "relative to the file's folder";
}

}  // namespace
}  // namespace fdm::daemon
