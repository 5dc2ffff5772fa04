#include "fdm/calibdb/thickness_steps.h"

#include <gtest/gtest.h>

#include "fdm/calibdb/defaults.h"
#include "fdm/calibdb/fitting.h"
#include "test_util.h"

namespace fdm::calibdb {
namespace {

constexpr double kV = 20.32;

// QuickSlice-style tables: every thickness a curve of its own, not quite consistent with the
// next (each has its own road cross-section at equal flow).
std::vector<FlowCurve> VendorTables() {
  std::vector<FlowCurve> out;
  const double spread[] = {1.00, 1.12, 0.95, 1.08};
  int i = 0;
  for (Length h : {Length::In(0.005), Length::In(0.0075), Length::In(0.010), Length::In(0.015)}) {
    std::vector<FlowKnot> knots;
    for (double w : {0.30, 0.50, 0.75, 1.02}) {
      knots.push_back({w * h.mm() * kV / spread[i], w});
    }
    out.push_back(*FlowCurve::PiecewiseLog(h, kV, knots, Length::Mm(0.30), Length::Mm(1.02)));
    ++i;
  }
  return out;
}

TEST(ThicknessSteps, ContinuousDefaultsJoinWithoutAStep) {
  const std::vector<ThicknessStep> steps = ThicknessSteps(DefaultCurves());
  ASSERT_EQ(steps.size(), 3u);
  for (const ThicknessStep& s : steps) {
    ASSERT_TRUE(s.common_flow);
    EXPECT_LT(s.max_abs_step.mm(), 1e-12);
    EXPECT_NEAR(s.boundary.mm(), std::sqrt(s.lower.mm() * s.upper.mm()), 1e-12);
  }
}

TEST(ThicknessSteps, VendorTablesShowSteps) {
  const std::vector<ThicknessStep> steps = ThicknessSteps(VendorTables());
  ASSERT_EQ(steps.size(), 3u);
  for (const ThicknessStep& s : steps) {
    ASSERT_TRUE(s.common_flow);
    // More than the 0.0035 in sheet of paper the thesis gauged transitions with.
    EXPECT_GT(s.max_abs_step.in(), 0.0035) << s.lower.in() << " -> " << s.upper.in();
  }
  // A consistent table set (one cross-section) has none, so the measure is not just h ratios.
  // Knots at the same flows with widths scaled by 1/h: w h is the same at every flow.
  std::vector<FlowCurve> consistent;
  const Length h0 = Length::In(0.005), h1 = Length::In(0.0075);
  std::vector<FlowKnot> k0, k1;
  for (double w : {0.3, 0.6, 1.0}) {
    k0.push_back({w * h0.mm() * kV, w});
    k1.push_back({w * h0.mm() * kV, w * h0.mm() / h1.mm()});
  }
  consistent.push_back(*FlowCurve::PiecewiseLog(h0, kV, k0, Length::Mm(0.3), Length::Mm(1.0)));
  consistent.push_back(
      *FlowCurve::PiecewiseLog(h1, kV, k1, Length::Mm(0.2), Length::Mm(1.0 * h0.mm() / h1.mm())));
  EXPECT_LT(ThicknessSteps(consistent)[0].max_abs_step.mm(), 1e-9);
}

TEST(ThicknessSteps, OnTheSameMeasurementsTheContinuousFitHasNoStepWherePiecewiseDoes) {
  const std::vector<FitPoint> points =
      testing::SyntheticPoints({0.94, 0.5, 0.01, 0.21}, kV, 6, 0.002);
  Result<FittedCurves> cont = FitFlowCurves(points, {FlowModelKind::kContinuous, 1, kV});
  Result<FittedCurves> piece = FitFlowCurves(points, {FlowModelKind::kPiecewiseLog, 2, kV});
  ASSERT_TRUE(cont) << cont.error().message();
  ASSERT_TRUE(piece) << piece.error().message();
  const std::vector<ThicknessStep> cs = ThicknessSteps(cont->curves);
  const std::vector<ThicknessStep> ps = ThicknessSteps(piece->curves);
  ASSERT_EQ(cs.size(), 3u);
  ASSERT_EQ(ps.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_LT(cs[i].max_abs_step.mm(), 1e-12);
    EXPECT_GT(ps[i].max_abs_step.mm(), 0.005) << i;
  }
}

TEST(ThicknessSteps, CurvesWithoutACommonFlowSaySo) {
  std::vector<FlowCurve> curves;
  curves.push_back(*FlowCurve::Continuous(Length::In(0.005), kV, {1, 0, 0, 0}, Length::Mm(0.3),
                                          Length::Mm(0.35)));
  curves.push_back(*FlowCurve::Continuous(Length::In(0.015), kV, {1, 0, 0, 0}, Length::Mm(0.8),
                                          Length::Mm(1.0)));
  const std::vector<ThicknessStep> steps = ThicknessSteps(curves);
  ASSERT_EQ(steps.size(), 1u);
  EXPECT_FALSE(steps[0].common_flow);
}

}  // namespace
}  // namespace fdm::calibdb
