// The simulated machine: the time a program of known moves takes (computed here from the
// kinematics, independently of the simulator's motion code), the width a road comes out at,
// underruns, and the faults of a move outside the envelope, a run-out spool and a failed heater.
#include <gtest/gtest.h>

#include <cmath>

#include "fdm/sim/deposit.h"
#include "fdm/sim/machine.h"
#include "fdm/sim/material.h"

namespace fdm::sim {
namespace {

using hwlink::Command;
using hwlink::FaultCode;

// A move of length L from rest to rest at cruise v and acceleration a: a trapezoid when it
// reaches v (L / v + v / a), else a triangle (2 sqrt(L / a)).
double RestToRest(double length, double v, double a) {
  if (length >= v * v / a) return length / v + v / a;
  return 2.0 * std::sqrt(length / a);
}

Executed Exec(Machine& m, const Command& c) {
  Executed e = m.Execute(c);
  EXPECT_EQ(e.fault, FaultCode::kNone) << hwlink::FormatCommand(c) << ": " << e.fault_message;
  return e;
}

TEST(MachineTime, AProgramOfKnownMovesTakesTheKinematicTimeWithinOnePercent) {
  const MachineModel model = MachineModel::Fdm1600();
  Machine m(model);
  double expected = 0.0;
  Exec(m, hwlink::Home{});
  expected += model.home_s;
  // Liquefier from 25 C to 270 C, first order: tau ln(245 / tolerance).
  Exec(m, hwlink::SetTemperature{hwlink::Heater::kLiquefier, 2700, true});
  expected += model.liquefier.time_constant_s * std::log(245.0 / model.liquefier.tolerance_c);
  // The platform to 0.254 mm, then settle.
  Exec(m, hwlink::ZStep{254, 254});
  expected +=
      RestToRest(0.254, model.z.max_speed_mm_s, model.z.acceleration_mm_s2) + model.z_settle_s;
  // Travel 100 mm along x at 100 mm/s, and 30 mm diagonally at 200 mm/s (the x and y limits
  // are equal, so a diagonal may go as fast as the axes' limit divided by cos 45).
  Exec(m, hwlink::Travel{{100000, 0}, 1000});
  expected += RestToRest(100.0, 100.0, model.x.acceleration_mm_s2);
  Exec(m, hwlink::Travel{{100000 + 21213, 21213}, 2000});
  expected +=
      RestToRest(std::hypot(21.213, 21.213), 200.0, model.x.acceleration_mm_s2 * std::sqrt(2.0));
  // A 50 mm road along y at the stadium head speed of 0.5 mm, 2.0 mm3/s at 0.254 mm.
  const double v = 2.0 / (0.254 * (0.5 - (1 - M_PI / 4) * 0.254));
  Exec(m, hwlink::Road{500, 2000, {{121213, 71213}}});
  expected += RestToRest(50.0, v, model.y.acceleration_mm_s2);
  Exec(m, hwlink::Dwell{1500});
  expected += 1.5;
  Exec(m, hwlink::End{});
  EXPECT_NEAR(m.now_s(), expected, 0.01 * expected);
  EXPECT_TRUE(m.Report().completed);
}

TEST(MachineTime, ASquareRoadStopsAtItsRightAngleCorners) {
  // A right angle at the junction-deviation rule: v^2 = a d sin(45) / (1 - sin(45)).
  MachineModel model = MachineModel::Fdm1600();
  Machine m(model);
  Exec(m, hwlink::Home{});
  Exec(m, hwlink::ZStep{254, 254});
  Exec(m, hwlink::Travel{{10000, 10000}, 1000});
  const double t0 = m.now_s();
  const double v = model.road_speed_mm_s;  // every road at the machine's head speed
  Exec(m, hwlink::Road{500, 2000, {{30000, 10000}, {30000, 30000}}});
  const double a = model.x.acceleration_mm_s2;
  const double s = std::sqrt(0.5);
  const double vc = std::min(v, std::sqrt(a * model.junction_deviation_mm * s / (1 - s)));
  // Each 20 mm leg: from rest (or vc) up to v, cruise, down to vc (or rest).
  const double leg = (v - vc) / a + v / a + (20.0 - (2 * v * v - vc * vc) / (2 * a)) / v;
  EXPECT_NEAR(m.now_s() - t0, 2 * leg, 0.01 * 2 * leg);
}

TEST(MachineMaterial, ARoadIsLaidAtTheWidthTheMaterialModelGives) {
  const MachineModel model = MachineModel::Fdm1600();
  Machine m(model);
  Exec(m, hwlink::Home{});
  Exec(m, hwlink::SetTemperature{hwlink::Heater::kChamber, 700, true});
  Exec(m, hwlink::SetTemperature{hwlink::Heater::kLiquefier, 2700, true});
  Exec(m, hwlink::ZStep{381, 381});
  Exec(m, hwlink::Travel{{10000, 10000}, 1000});
  // The flow calibdb's default table gives a 0.6 mm road at 0.381 mm and the head speed.
  const double h = 0.381, w = 0.6;
  const uint16_t flow_nl_s = static_cast<uint16_t>(
      std::lround(model.road_speed_mm_s * h * (w - (1 - M_PI / 4) * h) * 1000.0));
  const double q = flow_nl_s * 1e-3;
  const double liq = m.liquefier_decidegrees() / 10.0, ch = m.chamber_decidegrees() / 10.0;
  Exec(m, hwlink::Road{600, flow_nl_s, {{40000, 10000}}});
  ASSERT_EQ(m.measurements().size(), 1u);
  const RoadMeasurement& r = m.measurements()[0];
  const double v = model.road_speed_mm_s;  // the machine's setting, not the road's width
  EXPECT_NEAR(r.head_speed_mm_s, v, 1e-9);
  EXPECT_NEAR(r.commanded_width_mm, w, 1e-9);
  // The hidden truth, written out: thicker layers come out wider than calibdb's stadium.
  const MaterialModel& mm = model.material;
  const double f_liq = 1 - mm.liquefier_narrowing_per_c_mm * (liq - 270.0) * h;
  const double f_ch = 1 + mm.chamber_widening_per_c * (70.0 - ch);
  const double expected = q / (h * v) * (mm.k0 + mm.k1_per_mm * h) * f_liq * f_ch + mm.c1 * h;
  EXPECT_NEAR(r.laid_width_mm, expected, 0.002);
  EXPECT_GT(r.laid_width_mm, w * 1.02);  // a few percent off the defaults at this thickness
  // The deposit holds a band of that width across the road (rounded ends aside).
  const Deposit& d = m.deposit();
  int covered = 0;
  const int64_t i = static_cast<int64_t>(25.0 / d.cell_mm());
  for (int64_t j = static_cast<int64_t>(9.0 / d.cell_mm()); j < 11.0 / d.cell_mm(); ++j) {
    if (!d.Column(i, j).empty()) ++covered;
  }
  EXPECT_NEAR(covered * d.cell_mm(), r.laid_width_mm, d.cell_mm());
}

TEST(MachineMaterial, TheFlowNotTheCommandedWidthDecidesHowWideARoadComesOut) {
  // A machine moves at its set head speed; the width it lays follows from the flow. So a flow
  // from a calibrated table changes the width laid (what calibration is for), and the width a
  // ROAD names is only what the planner aimed at.
  const MachineModel model = MachineModel::Fdm1600();
  auto laid = [&](uint16_t width_um, uint16_t flow_nl_s, MachineModel mm) {
    Machine m(mm);
    Exec(m, hwlink::Home{});
    Exec(m, hwlink::ZStep{381, 381});
    Exec(m, hwlink::Travel{{10000, 10000}, 1000});
    Exec(m, hwlink::Road{width_um, flow_nl_s, {{30000, 10000}}});
    return m.measurements().back().laid_width_mm;
  };
  EXPECT_DOUBLE_EQ(laid(500, 3000, model), laid(600, 3000, model));
  EXPECT_GT(laid(500, 3300, model), laid(500, 3000, model) * 1.05);
  // With road_speed_mm_s = 0 each road's speed comes from its width and flow (a program of
  // unknown profile): then the width named decides, whatever the flow.
  MachineModel derived = model;
  derived.road_speed_mm_s = 0.0;
  EXPECT_NEAR(laid(500, 3000, derived), laid(500, 3300, derived), 1e-9);
}

TEST(MachineMaterial, AHotterLiquefierNarrowsThickRoadsAndACoolerChamberWidensThem) {
  const MaterialModel mm = MachineModel::Fdm1600().material;
  const double v = 20.32;
  EXPECT_LT(LaidWidthMm(mm, 2.0, 0.381, v, 290, 70), LaidWidthMm(mm, 2.0, 0.381, v, 270, 70));
  EXPECT_GT(LaidWidthMm(mm, 2.0, 0.381, v, 270, 50), LaidWidthMm(mm, 2.0, 0.381, v, 270, 70));
  // Thicker layers narrow more for the same rise.
  const double thin =
      LaidWidthMm(mm, 1.0, 0.127, v, 290, 70) / LaidWidthMm(mm, 1.0, 0.127, v, 270, 70);
  const double thick =
      LaidWidthMm(mm, 3.0, 0.381, v, 290, 70) / LaidWidthMm(mm, 3.0, 0.381, v, 270, 70);
  EXPECT_LT(thick, thin);
}

TEST(MachineUnderrun, AnEmptyQueueMidBuildIsCountedOncePerDrySpell) {
  Machine m(MachineModel::Fdm1600());
  Exec(m, hwlink::Home{});
  m.Idle(1.0, true);  // not building yet
  EXPECT_TRUE(m.Report().underruns.empty());
  Exec(m, hwlink::ZStep{254, 254});
  Exec(m, hwlink::Travel{{5000, 5000}, 1000});
  m.Idle(0.1, true);
  m.Idle(0.1, true);  // the same dry spell
  Exec(m, hwlink::Road{500, 2000, {{15000, 5000}}});
  m.Idle(0.2, false);  // waiting, not starved
  const double before = m.Report().deposited_volume_mm3;
  m.Idle(0.3, true);
  const BuildReport r = m.Report();
  // The blob at (15, 5): a disc 1.5 laid widths across, one layer thick, less the road's end.
  EXPECT_GT(r.deposited_volume_mm3, before);
  EXPECT_FALSE(m.deposit()
                   .Column(static_cast<int64_t>(15.0 / m.deposit().cell_mm()),
                           static_cast<int64_t>(5.35 / m.deposit().cell_mm()))
                   .empty());
  ASSERT_EQ(r.underruns.size(), 2u);
  EXPECT_EQ(r.underruns[0].z_step, 1u);
  EXPECT_DOUBLE_EQ(r.underruns[0].x_mm, 5.0);
  EXPECT_DOUBLE_EQ(r.underruns[1].x_mm, 15.0);
  Exec(m, hwlink::End{});
  m.Idle(1.0, true);  // after END the machine is not building
  EXPECT_EQ(m.Report().underruns.size(), 2u);
}

TEST(MachineFaults, AMoveOutsideTheEnvelopeFaultsAndTheHeadStaysWhereItWas) {
  Machine m(MachineModel::Fdm1600());
  EXPECT_EQ(m.Execute(hwlink::Travel{{1000, 1000}, 1000}).fault, FaultCode::kAxisLimit);  // unhomed
  Exec(m, hwlink::Home{});
  Exec(m, hwlink::ZStep{254, 254});
  Exec(m, hwlink::Travel{{1000, 1000}, 1000});
  const Executed e = m.Execute(hwlink::Road{500, 2000, {{2000, 1000}, {255000, 1000}}});
  EXPECT_EQ(e.fault, FaultCode::kAxisLimit);
  EXPECT_NE(e.fault_message.find("255.000"), std::string::npos) << e.fault_message;
  EXPECT_EQ(m.Execute(hwlink::Travel{{-1, 0}, 1000}).fault, FaultCode::kAxisLimit);
  EXPECT_EQ(m.Execute(hwlink::ZStep{300000, 254}).fault, FaultCode::kAxisLimit);
  const BuildReport r = m.Report();
  EXPECT_EQ(r.roads_laid, 0u);
  EXPECT_EQ(r.faults.size(), 4u);
  EXPECT_EQ(r.faults.back().kind, "axis-limit");
  // Still at (1, 1): a road from there lays 1 mm.
  Exec(m, hwlink::Road{500, 2000, {{2000, 1000}}});
  EXPECT_NEAR(m.measurements().back().length_mm, 1.0, 1e-9);
}

TEST(MachineFaults, TheFilamentRunsOutPartWayThroughARoad) {
  Machine m(MachineModel::Fdm1600());
  Exec(m, hwlink::Home{});
  Exec(m, hwlink::ZStep{254, 254});
  Exec(m, hwlink::Travel{{10000, 10000}, 1000});
  // 2.0 mm3/s at the machine's head speed: Q / v mm3 per mm of road.
  const double area = 2.0 / MachineModel::Fdm1600().road_speed_mm_s;
  m.RunOutOfFilament(5.0 * area);
  const Executed e = m.Execute(hwlink::Road{500, 2000, {{20000, 10000}}});
  EXPECT_EQ(e.fault, FaultCode::kFilamentOut);
  const BuildReport r = m.Report();
  EXPECT_NEAR(r.extruded_volume_mm3, 5.0 * area, 1e-9);
  EXPECT_NEAR(r.road_length_mm, 5.0, 1e-9);
  EXPECT_EQ(r.faults.back().kind, "filament-out");
  EXPECT_EQ(m.Execute(hwlink::Road{500, 2000, {{20000, 12000}}}).fault, FaultCode::kFilamentOut);
  // Travel still works; the head stopped at x = 15 mm.
  Exec(m, hwlink::Travel{{15000, 20000}, 1000});
  EXPECT_NEAR(m.Report().travel_length_mm, std::hypot(10, 10) + 10.0, 1e-6);
}

TEST(MachineFaults, AFailedHeaterFaultsItsWaitAndTheRoads) {
  Machine m(MachineModel::Fdm1600());
  Exec(m, hwlink::Home{});
  m.FailHeater(hwlink::Heater::kLiquefier);
  EXPECT_EQ(m.Execute(hwlink::SetTemperature{hwlink::Heater::kLiquefier, 2700, true}).fault,
            FaultCode::kHeaterFailure);
  Exec(m, hwlink::ZStep{254, 254});
  EXPECT_EQ(m.Execute(hwlink::Road{500, 2000, {{20000, 10000}}}).fault, FaultCode::kHeaterFailure);
}

TEST(MachinePower, APowerLossKeepsTheDepositAndLosesHoming) {
  Machine m(MachineModel::Fdm1600());
  Exec(m, hwlink::Home{});
  Exec(m, hwlink::ZStep{254, 254});
  Exec(m, hwlink::Road{500, 2000, {{20000, 0}}});
  const double before = m.Report().deposited_volume_mm3;
  EXPECT_GT(before, 0.0);
  m.PowerLoss();
  EXPECT_EQ(m.Execute(hwlink::Road{500, 2000, {{20000, 10000}}}).fault, FaultCode::kAxisLimit);
  EXPECT_DOUBLE_EQ(m.Report().deposited_volume_mm3, before);
}

}  // namespace
}  // namespace fdm::sim
