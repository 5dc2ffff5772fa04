// The configuration file and the settings that override it.
#include <gtest/gtest.h>

#include "../support/fails_with.h"
#include "fdm/sim/sim_config.h"

namespace fdm::sim {
namespace {

using test_support::FailsWith;

TEST(SimConfig, MachineKeysSetTheModelAndTheLinkIsPassedOn) {
  Result<SimConfig> c = ParseSimConfig(
      R"({"machine": {"envelope_x_mm": 300, "x_max_speed_mm_s": 120.5, "filament_mm3": 1000},
          "link": {"baud": 115200, "faults": [1, 2]}})",
      "sim.json");
  ASSERT_TRUE(c) << c.error().ToString();
  EXPECT_EQ(c->model.envelope_x_mm, 300.0);
  EXPECT_EQ(c->model.x.max_speed_mm_s, 120.5);
  EXPECT_EQ(c->model.filament_mm3, 1000.0);
  EXPECT_EQ(c->model.y.max_speed_mm_s, MachineModel::Fdm1600().y.max_speed_mm_s);
  EXPECT_EQ(c->link_json, R"({"baud":115200,"faults":[1,2]})");
}

TEST(SimConfig, UnknownKeysWrongTypesAndOutOfRangeValuesAreRefusedByName) {
  EXPECT_TRUE(FailsWith(ParseSimConfig(R"({"machine": {"envelope_x": 300}})", "sim.json"),
                        StatusCode::kDataError, "sim.json: machine.envelope_x is not a setting"));
  EXPECT_TRUE(FailsWith(ParseSimConfig(R"({"printer": {}})", "sim.json"), StatusCode::kDataError,
                        "\"printer\" is not a section"));
  EXPECT_TRUE(FailsWith(ParseSimConfig(R"({"machine": {"home_s": "15"}})", "sim.json"),
                        StatusCode::kDataError, "machine.home_s must be a number"));
  EXPECT_TRUE(FailsWith(ParseSimConfig(R"({"machine": {"deposit_cell_mm": 0.001}})", "sim.json"),
                        StatusCode::kDataError, "machine.deposit_cell_mm is 0.001, outside"));
  EXPECT_TRUE(FailsWith(ParseSimConfig(R"({"machine": {"home_s": 1, "home_s": 2}})", "sim.json"),
                        StatusCode::kDataError, "key \"home_s\" appears twice"));
  EXPECT_TRUE(FailsWith(ParseSimConfig("{", "sim.json"), StatusCode::kDataError,
                        "sim.json: not a JSON document"));
  EXPECT_TRUE(FailsWith(ParseSimConfig("[1]", "sim.json"), StatusCode::kDataError,
                        "must be a JSON object"));
}

TEST(SimConfig, SettingsOverrideTheFileAndNameWhatIsWrong) {
  MachineModel m = MachineModel::Fdm1600();
  ASSERT_TRUE(ApplyModelSetting("z_settle_s=0.25", m).ok());
  EXPECT_EQ(m.z_settle_s, 0.25);
  EXPECT_TRUE(FailsWith(ApplyModelSetting("z_settle=1", m), StatusCode::kInvalidArgument,
                        "z_settle is not a setting (known: envelope_x_mm"));
  EXPECT_TRUE(FailsWith(ApplyModelSetting("z_settle_s", m), StatusCode::kInvalidArgument,
                        "expected KEY=VALUE"));
  EXPECT_TRUE(FailsWith(ApplyModelSetting("z_settle_s=fast", m), StatusCode::kInvalidArgument,
                        "'fast' is not a number"));
  EXPECT_TRUE(FailsWith(ApplyModelSetting("z_settle_s=-1", m), StatusCode::kInvalidArgument,
                        "machine.z_settle_s is -1, outside [0, 60]"));
  EXPECT_EQ(m.z_settle_s, 0.25);  // a refused setting changes nothing
}

}  // namespace
}  // namespace fdm::sim
