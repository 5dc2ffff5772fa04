// Roads to program commands, the build-time estimate and G-code.
#include <gtest/gtest.h>

#include <numbers>

#include "fdm/pipeline/gcode_writer.h"
#include "fdm/pipeline/program_builder.h"
#include "fdm/pipeline/time_estimate.h"
#include "pipeline_test_util.h"

namespace fdm::pipeline {
namespace {

using testing::DefaultModel;
using testing::DefaultProfile;
using testing::Group;
using testing::Rectangle;

// Two z steps of a 20 mm square: one at 0.005 in; one at 0.015 in where a 0.005 in layer of a
// neighbouring square is laid too.
std::vector<StepRoads> TwoSteps(const slicer::FlowModel& model) {
  std::vector<StepRoads> steps(2);
  steps[0].z_mm = 0.127;
  steps[0].groups.push_back(Group({Rectangle(0, 0, 20, 20)}, 0.005, model, 0));
  steps[1].z_mm = 0.381;
  steps[1].groups.push_back(Group({Rectangle(25, 0, 45, 20)}, 0.005, model, 1));
  steps[1].groups.push_back(Group({Rectangle(0, 0, 20, 20)}, 0.015, model, 1));
  return steps;
}

ProgramBuild Build(const std::vector<StepRoads>& steps, const slicer::FlowModel& model) {
  Result<ProgramBuild> b =
      BuildProgram(steps, DefaultProfile(), model.HeadSpeedMmPerS(), "local", {});
  EXPECT_TRUE(b.has_value()) << b.error().ToString();
  return b ? std::move(*b) : ProgramBuild{};
}

TEST(ProgramBuilder, EveryRoadCommandCarriesItsRoadsWidthAndFlow) {
  auto model = DefaultModel();
  ASSERT_TRUE(model);
  const auto steps = TwoSteps(*model);
  const ProgramBuild b = Build(steps, *model);
  std::vector<std::pair<uint16_t, uint16_t>> expected;
  for (const StepRoads& s : steps) {
    for (const RoadGroup& g : s.groups) {
      for (const roads::LaidRoad& r : g.ordered.roads) {
        expected.push_back({static_cast<uint16_t>(std::lround(r.road.width_mm * 1000)),
                            static_cast<uint16_t>(std::lround(r.road.flow_mm3_per_s * 1000))});
      }
    }
  }
  std::vector<std::pair<uint16_t, uint16_t>> seen;
  const hwlink::Road* last = nullptr;
  for (const hwlink::Command& c : b.commands) {
    if (const auto* r = std::get_if<hwlink::Road>(&c)) {
      if (!last) seen.push_back({r->width_um, r->flow_nl_s});  // a road's first command
      last = r;
    } else {
      last = nullptr;
    }
  }
  EXPECT_EQ(seen, expected);
  EXPECT_EQ(b.program.header.totals.roads, expected.size());
}

TEST(ProgramBuilder, ZStepPerThicknessAndTheIndexPointsAtEachStep) {
  auto model = DefaultModel();
  ASSERT_TRUE(model);
  const ProgramBuild b = Build(TwoSteps(*model), *model);
  std::vector<std::pair<uint32_t, uint16_t>> z_steps;
  for (const hwlink::Command& c : b.commands) {
    if (const auto* z = std::get_if<hwlink::ZStep>(&c))
      z_steps.push_back({z->z_um, z->thickness_um});
  }
  const std::vector<std::pair<uint32_t, uint16_t>> expected = {{127, 127}, {381, 127}, {381, 381}};
  EXPECT_EQ(z_steps, expected);
  ASSERT_EQ(b.program.layers.size(), 2u);
  EXPECT_EQ(b.program.layers[1].z_um, 381u);
  EXPECT_GT(b.program.layers[1].start_ms, b.program.layers[0].start_ms);
  Result<std::vector<uint8_t>> bytes = hwlink::EncodeProgramFile(b.program);
  ASSERT_TRUE(bytes);
  EXPECT_TRUE(hwlink::DecodeProgramFile(*bytes).has_value());
}

TEST(ProgramBuilder, LongRoadsAreSplitIntoCommandsThatFitAFrame) {
  auto model = DefaultModel();
  ASSERT_TRUE(model);
  slicer::Contour disc;
  for (int i = 0; i < 3000; ++i) {
    const double a = 2 * std::numbers::pi * i / 3000;
    disc.points.push_back({40 + 30 * std::cos(a), 40 + 30 * std::sin(a)});
  }
  disc.area_mm2 = slicer::SignedArea(disc.points);
  std::vector<StepRoads> steps(1);
  steps[0].z_mm = 0.254;
  steps[0].groups.push_back(Group({disc}, 0.010, *model, 0));
  const ProgramBuild b = Build(steps, *model);
  size_t roads = 0, longest = 0;
  std::vector<uint8_t> one;
  for (const hwlink::Command& c : b.commands) {
    one.clear();
    ASSERT_TRUE(hwlink::EncodeCommand(c, one).ok());
    longest = std::max(longest, one.size());
    if (std::holds_alternative<hwlink::Road>(c)) ++roads;
  }
  EXPECT_LE(longest, hwlink::kMaxCommandSize);
  EXPECT_GT(roads, b.program.header.totals.roads);  // the perimeter needed several commands
}

TEST(ProgramBuilder, TotalsAreTheCommandsAndTheVolumeIsTheRoads) {
  auto model = DefaultModel();
  ASSERT_TRUE(model);
  const auto steps = TwoSteps(*model);
  const ProgramBuild b = Build(steps, *model);
  double volume = 0.0, length = 0.0;
  for (const StepRoads& s : steps) {
    for (const RoadGroup& g : s.groups) {
      for (const roads::LaidRoad& r : g.ordered.roads) {
        volume += r.road.VolumeMm3(g.thickness_mm);
        length += r.road.LengthMm();
      }
    }
  }
  const hwlink::ProgramTotals& t = b.program.header.totals;
  EXPECT_NEAR(t.deposition_um * 1e-3, length, 0.001 * length);
  // Flows are rounded to the nanolitre per second: 0.05 % at the smallest flow here.
  EXPECT_NEAR(t.volume_nl * 1e-3, volume, 0.001 * volume);
  EXPECT_EQ(t.z_steps, 2u);
  EXPECT_EQ(t.estimated_ms, static_cast<uint64_t>(std::llround(b.time.total_s * 1000)));
}

TEST(TimeEstimate, TrapezoidAndTriangleMatchTheirClosedForms) {
  // 100 mm at up to 50 mm/s, 1000 mm/s^2: accelerate 0.05 s over 1.25 mm, the same to stop.
  EXPECT_NEAR(TrapezoidSeconds(100, 0, 0, 50, 1000), 100.0 / 50 + 50.0 / 1000, 1e-12);
  // 1 mm never reaches 100 mm/s: peak sqrt(a L) = 31.6 mm/s.
  EXPECT_NEAR(TrapezoidSeconds(1, 0, 0, 100, 1000), 2 * std::sqrt(1000.0) / 1000, 1e-12);
  EXPECT_NEAR(TrapezoidSeconds(10, 50, 50, 50, 1000), 0.2, 1e-12);
}

MachineLimits Limits() {
  MachineLimits m;
  m.xy_acceleration_mm_s2 = 1000;
  m.junction_deviation_mm = 0.02;
  return m;
}

double RoadSeconds(std::vector<hwlink::PointUm> points, double v) {
  const std::vector<hwlink::Command> c = {hwlink::Road{500, 1000, std::move(points)}};
  return EstimateBuildTime(c, Limits(), v).deposition_s;
}

TEST(TimeEstimate, AStraightRoadInManyPiecesTakesAsLongAsInOne) {
  std::vector<hwlink::PointUm> many;
  for (int i = 1; i <= 100; ++i) many.push_back({i * 1000, 0});
  const double one = RoadSeconds({{100000, 0}}, 20);
  EXPECT_NEAR(one, 100.0 / 20 + 20.0 / 1000, 1e-9);
  EXPECT_NEAR(RoadSeconds(many, 20), one, 1e-9);
}

TEST(TimeEstimate, CornersSlowTheHeadDown) {
  const double straight = RoadSeconds({{20000, 0}, {40000, 0}}, 100);
  const double corner = RoadSeconds({{20000, 0}, {20000, 20000}}, 100);
  const double reversal = RoadSeconds({{20000, 0}, {0, 0}}, 100);
  EXPECT_GT(corner, straight);
  EXPECT_GT(reversal, corner);
  // A full stop at the reversal: two moves from rest to rest.
  EXPECT_NEAR(reversal, 2 * TrapezoidSeconds(20, 0, 0, 100, 1000), 1e-9);
}

TEST(TimeEstimate, PlatformHeatersAndStepsAddUp) {
  MachineLimits m = Limits();
  m.z_speed_mm_s = 5;
  m.z_acceleration_mm_s2 = 50;
  m.z_settle_s = 0.5;
  m.home_s = 10;
  m.ambient_c = 25;
  m.chamber_heating_c_per_s = 0.05;
  m.liquefier_heating_c_per_s = 2;
  const std::vector<hwlink::Command> c = {
      hwlink::Home{},
      hwlink::SetTemperature{hwlink::Heater::kChamber, 700, true},
      hwlink::SetTemperature{hwlink::Heater::kLiquefier, 2700, true},
      hwlink::ZStep{127, 127},
      hwlink::Road{500, 1000, {{10000, 0}}},
      hwlink::ZStep{381, 381},
      hwlink::ZStep{381, 127},  // a second thickness at the same height: no platform move
      hwlink::Travel{{0, 0}, 2000},
      hwlink::Dwell{250},
      hwlink::End{}};
  const TimeEstimate e = EstimateBuildTime(c, m, 20);
  EXPECT_NEAR(e.homing_s, 10, 1e-12);
  EXPECT_NEAR(e.heating_s, 45 / 0.05 + 245 / 2.0, 1e-9);
  const double platform = 0.5 + (TrapezoidSeconds(0.254, 0, 0, 5, 50) + 0.5);
  EXPECT_NEAR(e.platform_s, platform, 1e-9);
  EXPECT_NEAR(e.dwell_s, 0.25, 1e-12);
  ASSERT_EQ(e.steps.size(), 2u);
  EXPECT_NEAR(e.steps[0].start_s, 10 + e.heating_s, 1e-9);
  EXPECT_NEAR(e.steps[0].start_s + e.steps[0].seconds, e.steps[1].start_s, 1e-9);
  EXPECT_NEAR(e.steps[1].start_s + e.steps[1].seconds, e.total_s, 1e-9);
  EXPECT_NEAR(e.total_s,
              e.homing_s + e.heating_s + e.platform_s + e.deposition_s + e.travel_s + e.dwell_s,
              1e-9);
}

TEST(Gcode, ParsesAndItsTotalEIsTheProgramsVolume) {
  auto model = DefaultModel();
  ASSERT_TRUE(model);
  const ProgramBuild b = Build(TwoSteps(*model), *model);
  const BuildProfile profile = DefaultProfile();
  const std::string text =
      GcodeFromProgram(b.commands, b.kinds, profile, model->HeadSpeedMmPerS(), "test");
  const testing::ParsedGcode g = testing::ParseGcode(text);
  EXPECT_TRUE(g.errors.empty()) << g.errors.front();
  EXPECT_TRUE(g.millimetres && g.absolute && g.relative_e);
  const double d = profile.filament_diameter.mm();
  const double volume = g.total_e * std::numbers::pi * d * d / 4;
  EXPECT_NEAR(volume, b.program.header.totals.volume_nl * 1e-3, 1e-4 * volume);
  EXPECT_EQ(g.layer_comments, 2);
  EXPECT_EQ(g.height_comments, 3);  // two thicknesses at the second step
  EXPECT_EQ(g.z_changes, (std::vector<double>{0.127, 0.381}));
  EXPECT_EQ(text, GcodeFromProgram(b.commands, b.kinds, profile, model->HeadSpeedMmPerS(), "test"));
}

TEST(Gcode, EachRoadKeepsItsOwnFlowAtAStepOfSeveralThicknesses) {
  auto model = DefaultModel();
  ASSERT_TRUE(model);
  const ProgramBuild b = Build(TwoSteps(*model), *model);
  const std::string text =
      GcodeFromProgram(b.commands, b.kinds, DefaultProfile(), model->HeadSpeedMmPerS(), "test");
  // E per millimetre of the first road after each ";HEIGHT:" of the second step.
  std::vector<double> e_per_mm;
  std::istringstream in(text);
  std::string line;
  double x = 0, y = 0;
  bool want = false, second_step = false;
  while (std::getline(in, line)) {
    if (line == ";Z:0.381") second_step = true;
    if (second_step && line.rfind(";HEIGHT:", 0) == 0) want = true;
    double nx = 0, ny = 0, e = 0;
    if (std::sscanf(line.c_str(), "G0 X%lf Y%lf", &nx, &ny) == 2) {
      x = nx;
      y = ny;
    } else if (std::sscanf(line.c_str(), "G1 X%lf Y%lf E%lf", &nx, &ny, &e) == 3) {
      if (want) {
        e_per_mm.push_back(e / std::hypot(nx - x, ny - y));
        want = false;
      }
      x = nx;
      y = ny;
    }
  }
  ASSERT_EQ(e_per_mm.size(), 2u);
  const double ratio = e_per_mm[1] / e_per_mm[0];  // 0.015 in against 0.005 in, same width
  Result<double> thin = model->FlowRate(Length::In(0.005), Length::In(0.020));
  Result<double> thick = model->FlowRate(Length::In(0.015), Length::In(0.020));
  ASSERT_TRUE(thin && thick);
  EXPECT_NEAR(ratio, *thick / *thin, 0.01 * ratio);
}

}  // namespace
}  // namespace fdm::pipeline
