// The settings of fdm-sim serve: the config file's `link` object, the --fault form and the value
// parsers, each error naming the key or flag and the value.
#include <gtest/gtest.h>

#include <cmath>

#include "fdm/sim/link_settings.h"

namespace fdm::sim {
namespace {

using namespace std::chrono_literals;

TEST(ServeSettings, LinkObjectSetsEveryField) {
  LinkSettings s;
  ASSERT_TRUE(ApplyLinkJson(R"({"machine_id": "sim-2", "baud_bits_per_s": 115200,
      "command_queue_commands": 128, "receive_buffer_bytes": 64, "link_timeout_ms": 1500,
      "speed_factor": "max", "underrun_after_ms": 20, "bit_error_rate_per_bit": 1e-4,
      "drop_rate_per_byte": 0.01, "noise_direction": "to-host", "seed": 9,
      "faults": [{"kind": "disconnect", "after_bytes": 4000, "lasts_ms": 300},
                 {"kind": "filament-out", "at_s": 2, "after_mm3": 50}]})",
                            "sim.json", s)
                  .ok());
  EXPECT_EQ(s.machine.machine_id, "sim-2");
  EXPECT_EQ(s.baud, 115200u);
  EXPECT_EQ(s.machine.capacity, 128);
  EXPECT_EQ(s.machine.max_payload, 64);
  EXPECT_EQ(s.machine.link_timeout, 1500ms);
  EXPECT_TRUE(s.max_speed());
  EXPECT_EQ(s.underrun_after, 20ms);
  EXPECT_DOUBLE_EQ(s.noise.bit_error_rate, 1e-4);
  EXPECT_DOUBLE_EQ(s.noise.drop_rate, 0.01);
  EXPECT_EQ(s.noise.direction, LineDirection::kToHost);
  EXPECT_EQ(s.seed, 9u);
  ASSERT_EQ(s.faults.size(), 2u);
  EXPECT_EQ(s.faults[0].kind, FaultKind::kDisconnect);
  EXPECT_EQ(s.faults[0].after_bytes, 4000u);
  EXPECT_EQ(s.faults[0].lasts, 300ms);
  EXPECT_EQ(s.faults[1].kind, FaultKind::kFilamentOut);
  EXPECT_DOUBLE_EQ(*s.faults[1].at_s, 2.0);
  EXPECT_DOUBLE_EQ(s.faults[1].after_mm3, 50.0);
}

TEST(ServeSettings, LinkObjectErrorsNameTheKeyAndValue) {
  const std::pair<const char*, const char*> cases[] = {
      {R"({"baud": 9600})", "sim.json: link.baud: unknown key"},
      {R"({"baud_bits_per_s": 12})", "link.baud_bits_per_s: expected an integer from 300"},
      {R"({"baud_bits_per_s": "fast"})",
       "link.baud_bits_per_s: expected an integer, found \"fast\""},
      {R"({"command_queue_commands": 0})", "link.command_queue_commands"},
      {R"({"receive_buffer_bytes": 241})", "link.receive_buffer_bytes"},
      {R"({"speed_factor": -2})", "link.speed_factor"},
      {R"({"machine_id": ""})", "link.machine_id"},
      {R"({"drop_rate_per_byte": 0.9})", "link.drop_rate_per_byte: expected a probability"},
      {R"({"noise_direction": "sideways"})", "link.noise_direction"},
      {R"({"faults": [{"kind": "gremlins"}]})", "link.faults[0].kind: unknown fault 'gremlins'"},
      {R"({"faults": [{"kind": "stall", "at_s": 1, "after_bytes": 2}]})",
       "link.faults[0].after_bytes: give at_s or after_bytes"},
      {R"({"faults": {"kind": "stall"}})", "link.faults: expected an array"},
      {R"([1])", "link: expected an object"},
  };
  for (const auto& [json, message] : cases) {
    LinkSettings s;
    const Status st = ApplyLinkJson(json, "sim.json", s);
    EXPECT_EQ(st.code(), StatusCode::kDataError) << json;
    EXPECT_NE(st.message().find(message), std::string::npos)
        << json << ": expected '" << message << "' in: " << st.message();
  }
}

TEST(ServeSettings, FaultFlagForms) {
  Result<FaultSpec> f = ParseFaultFlag("--fault", "disconnect@4000bytes+300ms");
  ASSERT_TRUE(f) << f.error().ToString();
  EXPECT_EQ(f->kind, FaultKind::kDisconnect);
  EXPECT_EQ(f->after_bytes, 4000u);
  EXPECT_EQ(f->lasts, 300ms);
  EXPECT_FALSE(f->at_s);
  f = ParseFaultFlag("--fault", "stall@1.5s");
  ASSERT_TRUE(f);
  EXPECT_DOUBLE_EQ(*f->at_s, 1.5);
  EXPECT_FALSE(f->lasts) << "a stall without a duration lasts until cleared";
  for (const char* bad : {"stall", "stall@", "stall@1", "stall@1s+", "stall@1s+2", "nap@1s",
                          "stall@-1s", "stall@xbytes"}) {
    Result<FaultSpec> r = ParseFaultFlag("--fault", bad);
    ASSERT_FALSE(r) << bad;
    EXPECT_EQ(r.error().code(), StatusCode::kInvalidArgument) << bad;
    EXPECT_EQ(r.error().message().rfind("--fault: ", 0), 0u) << r.error().message();
  }
}

TEST(ServeSettings, DurationsNeedTheirUnit) {
  const ValueSource flag{"--link-timeout", true};
  EXPECT_EQ(*ParseDurationValue(flag, "250ms"), 250ms);
  EXPECT_EQ(*ParseDurationValue(flag, "2min"), 120s);
  Result<hwlink::Duration> bare = ParseDurationValue(flag, "3");
  ASSERT_FALSE(bare);
  EXPECT_NE(bare.error().message().find("with its unit"), std::string::npos);
  EXPECT_FALSE(ParseDurationValue(flag, "2days"));
  EXPECT_TRUE(std::isinf(*ParseSpeedValue({"--speed", true}, "max")));
  EXPECT_FALSE(ParseSpeedValue({"--speed", true}, "0"));
}

}  // namespace
}  // namespace fdm::sim
