// The column model: a swept road covers its capsule (area L w + pi w^2 / 4, at any angle),
// layers stack into one interval, gaps stay, tiles follow the area built on; and the build
// report's JSON parses with a unit on every number's key.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "fdm/sim/build_report.h"
#include "fdm/sim/deposit.h"
#include "fdm/sim/machine.h"

namespace fdm::sim {
namespace {

TEST(Deposit, ASweptRoadCoversItsCapsuleAtAnyAngle) {
  for (double angle : {0.0, 0.3, M_PI / 4, 1.2, M_PI / 2, 2.5}) {
    Deposit d(0.02);
    const double l = 10.0, w = 0.5;
    const double x0 = 20.003, y0 = 20.007;  // off the cell grid: no ties at the edges
    d.AddSegment(x0, y0, x0 + l * std::cos(angle), y0 + l * std::sin(angle), w, 0.3, 0.2);
    const double area = l * w + M_PI * w * w / 4;
    EXPECT_NEAR(d.VolumeMm3(), area * 0.2, 0.01 * area * 0.2) << "angle " << angle;
  }
}

TEST(Deposit, AZeroLengthSegmentLaysADisc) {
  Deposit d(0.01);
  d.AddSegment(5.003, 5.007, 5.003, 5.007, 1.0, 0.1, 0.1);
  EXPECT_NEAR(d.VolumeMm3(), M_PI * 0.25 * 0.1, 0.01 * M_PI * 0.25 * 0.1);
}

TEST(Deposit, LayersThatTouchAreOneIntervalAndGapsStay) {
  Deposit d(0.05);
  d.AddSegment(1, 1, 2, 1, 0.4, 0.254, 0.254);
  d.AddSegment(1, 1, 2, 1, 0.4, 0.509, 0.254);              // on top, within a micrometre
  d.AddSegment(1, 1, 2, 1, 0.4, 1.0, 0.2);                  // above a gap
  d.AddSegment(1, 1, 2, 1, 0.4, 0.254, 0.254);              // again: already there
  const std::span<const ZInterval> col = d.Column(30, 20);  // (1.525, 1.025) mm
  ASSERT_EQ(col.size(), 2u);
  EXPECT_FLOAT_EQ(col[0].lo, 0.0f);
  EXPECT_NEAR(col[0].hi, 0.509, 1e-6);
  EXPECT_NEAR(col[1].lo, 0.8, 1e-6);
  // A lower interval that bridges the gap joins all three.
  d.AddSegment(1, 1, 2, 1, 0.4, 0.8, 0.3);
  ASSERT_EQ(d.Column(30, 20).size(), 1u);
  EXPECT_NEAR(d.Column(30, 20)[0].hi, 1.0, 1e-6);
}

TEST(Deposit, TilesFollowTheAreaBuiltOnNotTheEnvelope) {
  Deposit d(0.05);
  d.AddSegment(10, 10, 11, 10, 0.5, 0.2, 0.2);
  d.AddSegment(240, 240, 241, 240, 0.5, 0.2, 0.2);
  // 3.2 mm tiles: the first road lies in one, the second on a corner of four.
  EXPECT_EQ(d.tiles(), 5u);
  const CellBounds b = d.Bounds();
  EXPECT_EQ(b.x0, static_cast<int64_t>(std::ceil(9.75 / 0.05 - 0.5)));
  EXPECT_EQ(b.x1, static_cast<int64_t>(std::floor(241.25 / 0.05 - 0.5)));
}

TEST(BuildReport, TheJsonParsesAndEveryMeasuredKeyNamesItsUnit) {
  Machine m(MachineModel::Fdm1600());
  m.Execute(hwlink::Home{});
  m.Execute(hwlink::ZStep{254, 254});
  m.Execute(hwlink::Road{500, 2000, {{20000, 0}}});
  m.Idle(1.0, true);
  m.Execute(hwlink::Travel{{300000, 0}, 1000});  // a fault
  const nlohmann::json j = nlohmann::json::parse(BuildReportJson(m.Report()));
  // Keys that are counts, flags or text carry no unit; every other number's key ends in one.
  const std::vector<std::string> unitless = {"completed",
                                             "commands_executed",
                                             "last_executed_index",
                                             "z_steps",
                                             "roads_laid",
                                             "roads_slowed",
                                             "tiles",
                                             "layers",
                                             "roads",
                                             "z_step",
                                             "command_index",
                                             "kind",
                                             "message",
                                             "frames_received",
                                             "crc_errors",
                                             "retransmissions_seen",
                                             "naks_sent",
                                             "disconnects"};
  const std::vector<std::string> units = {"_s", "_mm", "_mm3", "_c", "_bytes"};
  std::function<void(const nlohmann::json&)> check = [&](const nlohmann::json& v) {
    if (v.is_array()) {
      for (const auto& e : v) check(e);
      return;
    }
    if (!v.is_object()) return;
    for (const auto& [k, e] : v.items()) {
      if (e.is_number() && std::find(unitless.begin(), unitless.end(), k) == unitless.end()) {
        EXPECT_TRUE(std::any_of(units.begin(), units.end(), [&](const std::string& u) {
          return k.size() > u.size() && k.compare(k.size() - u.size(), u.size(), u) == 0;
        })) << k;
      }
      check(e);
    }
  };
  check(j);
  EXPECT_EQ(j["underruns"].size(), 1u);
  EXPECT_EQ(j["faults"][0]["kind"], "axis-limit");
  EXPECT_EQ(j["layers_by_thickness"][0]["thickness_mm"], 0.254);
}

}  // namespace
}  // namespace fdm::sim
