#include "fdm/calibdb/thickness_steps.h"

#include <gtest/gtest.h>

#include "fdm/calibdb/defaults.h"
#include "fdm/calibdb/fitting.h"
#include "test_util.h"

namespace fdm::calibdb {
namespace {

constexpr double kV = 20.32;
const ContinuousCoefficients kStadium = StadiumCoefficients();

const std::vector<Length> kLayers = {Length::In(0.005), Length::In(0.0075), Length::In(0.010),
                                     Length::In(0.015)};
constexpr double kWidthsMm[] = {0.40, 0.52, 0.66, 0.80};

// The machine: stadium roads. Measurements of it at each layer and width.
std::vector<FitPoint> MachinePoints(double extra_at_0075_mm = 0.0) {
  std::vector<FitPoint> out;
  for (Length h : kLayers) {
    for (double w : kWidthsMm) {
      const double q = kV * (w * h.mm() - kStadium.c1 * h.mm() * h.mm());
      const double extra = std::fabs(h.in() - 0.0075) < 1e-9 ? extra_at_0075_mm : 0.0;
      out.push_back({h, q, Length::Mm(w + extra)});
    }
  }
  return out;
}

// Vendor-style tables, one per thickness, whose knots are the machine's own (width, flow) pairs,
// each table's widths shifted by `shift_mm[i]`.
std::vector<FlowCurve> Tables(const double (&shift_mm)[4]) {
  std::vector<FlowCurve> out;
  for (size_t i = 0; i < kLayers.size(); ++i) {
    const Length h = kLayers[i];
    std::vector<FlowKnot> knots;
    for (double w : kWidthsMm) {
      knots.push_back({kV * (w * h.mm() - kStadium.c1 * h.mm() * h.mm()), w + shift_mm[i]});
    }
    out.push_back(*FlowCurve::PiecewiseLog(h, kV, knots, Length::Mm(kWidthsMm[0] + shift_mm[i]),
                                           Length::Mm(kWidthsMm[3] + shift_mm[i])));
  }
  return out;
}

// Tables that reproduce the machine have no step, although a rounded road's geometry differs
// between thicknesses (a figure from the curves alone gives about 0.001 in here).
TEST(ThicknessSteps, TablesThatReproduceTheMachineHaveNoStep) {
  const std::vector<ThicknessStep> steps = ThicknessSteps(Tables({0, 0, 0, 0}), MachinePoints());
  ASSERT_EQ(steps.size(), 3u);
  for (const ThicknessStep& s : steps) {
    ASSERT_TRUE(s.measured);
    EXPECT_EQ(s.lower_points, 4);
    EXPECT_NEAR(s.step.in(), 0.0, 1e-12) << s.lower.in() << " -> " << s.upper.in();
  }
}

// A table that predicts 0.002 in too narrow at 0.0075 in makes the machine lay 0.002 in wider
// there than commanded: a step of +0.002 in into that thickness and -0.002 in out of it.
TEST(ThicknessSteps, ATableThatIsOffAtOneThicknessShowsItsKnownStep) {
  const double off = -Length::In(0.002).mm();
  const std::vector<ThicknessStep> steps = ThicknessSteps(Tables({0, off, 0, 0}), MachinePoints());
  ASSERT_EQ(steps.size(), 3u);
  EXPECT_NEAR(steps[0].step.in(), 0.002, 1e-9);
  EXPECT_NEAR(steps[1].step.in(), -0.002, 1e-9);
  EXPECT_NEAR(steps[2].step.in(), 0.0, 1e-9);
  EXPECT_GT(steps[0].step.in(), 0.0035 / 2);  // more than half the thesis' paper gauge
}

// A continuous fit cannot follow a machine that lays 0.002 in wider at one thickness only; its
// step is no longer 0 by construction but shows the error it leaves.
TEST(ThicknessSteps, AContinuousFitShowsTheStepItCannotFollow) {
  const std::vector<FitPoint> even = MachinePoints();
  const std::vector<FitPoint> odd = MachinePoints(Length::In(0.002).mm());
  Result<FittedCurves> fe = FitFlowCurves(even, {FlowModelKind::kContinuous, 1, kV});
  Result<FittedCurves> fo = FitFlowCurves(odd, {FlowModelKind::kContinuous, 1, kV});
  ASSERT_TRUE(fe) << fe.error().message();
  ASSERT_TRUE(fo) << fo.error().message();
  for (const ThicknessStep& s : ThicknessSteps(fe->curves, even)) {
    EXPECT_NEAR(s.step.mm(), 0.0, 1e-9);
  }
  const std::vector<ThicknessStep> so = ThicknessSteps(fo->curves, odd);
  ASSERT_EQ(so.size(), 3u);
  EXPECT_GT(so[0].step.in(), 0.001);
  EXPECT_LT(so[1].step.in(), -0.001);
}

TEST(ThicknessSteps, CurvesWithoutMeasurementsHaveNoStatedStep) {
  const std::vector<ThicknessStep> steps = ThicknessSteps(DefaultCurves(), {});
  ASSERT_EQ(steps.size(), 3u);
  for (const ThicknessStep& s : steps) EXPECT_FALSE(s.measured);
}

}  // namespace
}  // namespace fdm::calibdb
