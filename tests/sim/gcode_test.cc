// The G-code reader: what each code becomes, the layer thickness from z, E to volume, and
// line-numbered errors; and a PrusaSlicer cube replayed to its mesh volume.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "../common/temp_dir.h"
#include "../support/fails_with.h"
#include "fdm/common/input_file.h"
#include "fdm/mesh/mesh_generators.h"
#include "fdm/mesh/stl_writer.h"
#include "fdm/sim/gcode_reader.h"
#include "fdm/sim/machine.h"
#include "fdm/sim/material.h"
#include "fdm/sim/replay.h"
#include "fdm/sim/verify.h"

namespace fdm::sim {
namespace {

using test_support::FailsWith;

struct Read {
  std::vector<hwlink::Command> commands;
  std::vector<uint64_t> lines;
  Result<GcodeSummary> summary = Status::Internal("not read");
};

Read ReadText(const std::string& text, GcodeOptions o = {}) {
  Read r;
  r.summary = ReadGcode(text, "part.gcode", o, [&](const hwlink::Command& c, uint64_t line) {
    r.commands.push_back(c);
    r.lines.push_back(line);
    return Status::Ok();
  });
  return r;
}

TEST(Gcode, MovesBecomeHomeTemperaturesZStepsTravelsAndRoads) {
  const std::string text =
      "; a comment\n"
      "G21 ; millimetres\n"
      "G90\n"
      "M83\n"
      "M140 S60\n"
      "M109 S215\n"
      "G28\n"
      "G1 Z0.2 F600\n"
      "G1 X10 Y10 F6000\n"
      "G1 X30 Y10 E1.0 F1200 (a road)\n"
      "G1 X30 Y30 E1.0\n"
      "G1 E-0.8 F2400\n"
      "G1 Z0.4\n"
      "G1 X10 Y30 E1.0 F1200\n"
      "N12 G4 P250*57\n"
      "M106 S255\n"
      "M117 Printing layer 2\n";
  Read r = ReadText(text);
  ASSERT_TRUE(r.summary) << r.summary.error().ToString();
  std::vector<std::string> names;
  for (const auto& c : r.commands) names.emplace_back(hwlink::CommandName(c));
  const std::vector<std::string> want = {"SET_TEMPERATURE",
                                         "SET_TEMPERATURE",
                                         "HOME",
                                         "TRAVEL",
                                         "Z_STEP",
                                         "ROAD",
                                         "Z_STEP",
                                         "ROAD",
                                         "DWELL",
                                         "END"};
  EXPECT_EQ(names, want);
  const auto& chamber = std::get<hwlink::SetTemperature>(r.commands[0]);
  EXPECT_EQ(chamber.heater, hwlink::Heater::kChamber);
  EXPECT_FALSE(chamber.wait);
  const auto& liquefier = std::get<hwlink::SetTemperature>(r.commands[1]);
  EXPECT_EQ(liquefier.target_decidegrees, 2150);
  EXPECT_TRUE(liquefier.wait);
  EXPECT_EQ(std::get<hwlink::ZStep>(r.commands[4]), (hwlink::ZStep{200, 200}));
  // Two segments of equal width and flow join into one road.
  const auto& road = std::get<hwlink::Road>(r.commands[5]);
  ASSERT_EQ(road.points.size(), 2u);
  // 1 mm of 1.75 mm filament over 20 mm: the cross-section, at 20 mm/s and 0.2 mm layers.
  const double area = M_PI / 4 * 1.75 * 1.75 / 20.0;
  EXPECT_NEAR(road.flow_nl_s, area * 20.0 * 1000.0, 1.0);
  EXPECT_NEAR(road.width_um, (area / 0.2 + kStadiumSides * 0.2) * 1000.0, 1.0);
  // The machine gets the head speed back from width, flow and thickness.
  EXPECT_NEAR(RoadHeadSpeedMmS(road.flow_nl_s * 1e-3, road.width_um * 1e-3, 0.2), 20.0, 0.05);
  EXPECT_EQ(std::get<hwlink::ZStep>(r.commands[6]), (hwlink::ZStep{400, 200}));
  EXPECT_EQ(std::get<hwlink::Dwell>(r.commands[8]).ms, 250u);
  EXPECT_EQ(r.lines[5], 10u);  // a joined road reports the line it started on
  EXPECT_EQ(r.summary->skipped_codes, 2u);
  EXPECT_NEAR(r.summary->extruded_mm3, 3 * M_PI / 4 * 1.75 * 1.75, 1e-9);
}

TEST(Gcode, InchesRelativeMovesAbsoluteEAndG92) {
  Read r = ReadText("G20\nG28\nG91\nG1 Z0.01 F60\nM82\nG92 E10\nG1 X1 E10.1 F120\nG1 X1 E10.2\n");
  ASSERT_TRUE(r.summary) << r.summary.error().ToString();
  ASSERT_EQ(r.commands.size(), 4u);
  EXPECT_EQ(std::get<hwlink::ZStep>(r.commands[1]), (hwlink::ZStep{254, 254}));
  const auto& road = std::get<hwlink::Road>(r.commands[2]);
  ASSERT_EQ(road.points.size(), 2u);
  EXPECT_EQ(road.points[1], (hwlink::PointUm{50800, 0}));
}

TEST(Gcode, ATravelBeforeAnyFeedRateGoesAtTheAxesLimits) {
  Read r = ReadText("G28\nG1 X10 Y10\n");
  ASSERT_TRUE(r.summary) << r.summary.error().ToString();
  ASSERT_EQ(r.commands.size(), 3u);
  EXPECT_EQ(std::get<hwlink::Travel>(r.commands[1]).speed_dmm_s, 65535);
}

TEST(Gcode, ErrorsNameTheFileTheLineAndTheWord) {
  EXPECT_TRUE(FailsWith(ReadText("G28\nG1 X10 Yabc\n").summary, StatusCode::kDataError,
                        "part.gcode:2: 'Yabc' is not a number"));
  EXPECT_TRUE(
      FailsWith(ReadText("G28\n\n\nG1 X1e5\n").summary, StatusCode::kDataError, "part.gcode:4:"));
  EXPECT_TRUE(FailsWith(ReadText("G1 X10 (open\n").summary, StatusCode::kDataError,
                        "part.gcode:1: a comment in parentheses is not closed"));
  EXPECT_TRUE(FailsWith(ReadText("M104 S900\n").summary, StatusCode::kDataError,
                        "part.gcode:1: M104 temperature 900 C is outside 0 to 500 C"));
  EXPECT_TRUE(FailsWith(ReadText("X10\n").summary, StatusCode::kDataError,
                        "part.gcode:1: 'X10' is not a G or M code"));
  EXPECT_TRUE(FailsWith(ReadText("G1 X1 Y1 E1 F600\n").summary, StatusCode::kDataError,
                        "part.gcode:1: a road on the platform"));
  EXPECT_TRUE(FailsWith(ReadText("G1 Z1 F600\nG1 X5 E1\nG1 Z0.5\nG1 X9 E2\n").summary,
                        StatusCode::kDataError, "part.gcode:4: a road at z 0.500 mm, below"));
  EXPECT_TRUE(FailsWith(ReadText("G1 X1 Y1 F0\n").summary, StatusCode::kDataError,
                        "part.gcode:1: feed rate F0 is not positive"));
  EXPECT_TRUE(FailsWith(ReadText("G1 X2000000\n").summary, StatusCode::kDataError,
                        "not a number within +-1e+06"));
  EXPECT_TRUE(FailsWith(ReadText(std::string(70000, ' ') + "G1\n").summary, StatusCode::kDataError,
                        "part.gcode:1: the line is 70002 bytes long"));
  std::string many = "G1";
  for (int i = 0; i < 65; ++i) many += " X1";
  EXPECT_TRUE(FailsWith(ReadText(many).summary, StatusCode::kDataError,
                        "part.gcode:1: more than 64 words"));
  GcodeOptions few;
  few.max_commands = 2;
  EXPECT_TRUE(FailsWith(ReadText("G28\nG28\nG28\n", few).summary, StatusCode::kDataError,
                        "part.gcode:3: more than 2 commands"));
  GcodeOptions thin;
  thin.filament_diameter_mm = 0.0;
  EXPECT_TRUE(FailsWith(ReadText("G28\n", thin).summary, StatusCode::kInvalidArgument,
                        "filament diameter 0 mm"));
}

TEST(Gcode, AFileWithoutHomingFaultsOnTheMachineAtItsFirstMove) {
  Machine m(MachineModel::Fdm1600());
  Result<ReplayOutcome> r = ReplayGcode("G21\nG1 X10 Y10 F600\n", "part.gcode", {}, m);
  ASSERT_TRUE(r) << r.error().ToString();
  ASSERT_TRUE(r->fault);
  EXPECT_EQ(r->fault->code, hwlink::FaultCode::kAxisLimit);
  EXPECT_EQ(r->fault->line, 2u);
}

// A 20 mm cube sliced by PrusaSlicer (when installed) replays to its mesh volume within 5 %.
TEST(Gcode, APrusaSlicerCubeReplaysToItsMeshVolumeWithinFivePercent) {
  if (std::system("command -v prusa-slicer >/dev/null 2>&1") != 0) {
    GTEST_SKIP() << "prusa-slicer is not on PATH";
  }
  testing::TempDir dir;
  const std::string stl = dir.File("cube.stl"), gcode = dir.File("cube.gcode");
  const mesh::Mesh cube = mesh::MakeBlock({0, 0, 0}, {20, 20, 20});
  ASSERT_TRUE(mesh::WriteStlFile(stl, cube).ok());
  const std::string cmd =
      "prusa-slicer --export-gcode --layer-height 0.2 --first-layer-height 0.2 "
      "--fill-density 100% --fill-pattern rectilinear --skirts 0 --output '" +
      gcode + "' '" + stl + "' >'" + dir.File("prusa.log") + "' 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << "prusa-slicer failed; see " << dir.File("prusa.log");
  Machine m(MachineModel::Fdm1600());
  Result<ReplayOutcome> r = ReplayFile(gcode, {}, m);
  ASSERT_TRUE(r) << r.error().ToString();
  ASSERT_FALSE(r->fault) << r->fault->message << " at line " << r->fault->line;
  const BuildReport report = m.Report();
  EXPECT_TRUE(report.completed);
  EXPECT_EQ(report.z_steps, 100u);
  EXPECT_NEAR(report.top_z_mm, 20.0, 1e-6);
  EXPECT_NEAR(report.deposited_volume_mm3, 8000.0, 0.05 * 8000.0);
  Result<VerifyResult> v = Verify(m.deposit(), cube, {CentroidOffset(m.deposit(), cube)});
  ASSERT_TRUE(v) << v.error().ToString();
  EXPECT_NEAR(v->volume_error_percent, 0.0, 5.0) << VerifyResultText(*v);
}

}  // namespace
}  // namespace fdm::sim
