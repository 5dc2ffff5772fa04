#include "fdm/calibdb/fitting.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "test_util.h"

namespace fdm::calibdb {
namespace {

using testing::SyntheticPoints;
using testing::TrueWidth;

constexpr double kV = 20.32;

TEST(Fitting, ContinuousRecoversSyntheticCoefficients) {
  const ContinuousCoefficients truth{0.93, 0.45, 0.012, 0.19};
  const std::vector<FitPoint> points = SyntheticPoints(truth, kV, 6, 0.0);
  Result<FittedCurves> fit = FitFlowCurves(points, {FlowModelKind::kContinuous, 1, kV});
  ASSERT_TRUE(fit) << fit.error().message();
  ASSERT_EQ(fit->curves.size(), 4u);
  const ContinuousCoefficients& k = fit->curves[0].coefficients();
  EXPECT_NEAR(k.k0, truth.k0, 1e-8);
  EXPECT_NEAR(k.k1_per_mm, truth.k1_per_mm, 1e-7);
  EXPECT_NEAR(k.c0_mm, truth.c0_mm, 1e-8);
  EXPECT_NEAR(k.c1, truth.c1, 1e-7);
  EXPECT_LT(fit->rms_mm, 1e-10);
  // Every curve of the fit shares the surface.
  for (const FlowCurve& c : fit->curves) EXPECT_EQ(c.coefficients(), k);
}

TEST(Fitting, ContinuousWithNoiseStaysWithinTolerance) {
  const ContinuousCoefficients truth{0.97, -0.2, 0.005, 0.23};
  const double noise = 0.003;  // 3 micrometres, about what a micrometer reads
  const std::vector<FitPoint> points = SyntheticPoints(truth, kV, 8, noise);
  Result<FittedCurves> fit = FitFlowCurves(points, {FlowModelKind::kContinuous, 1, kV});
  ASSERT_TRUE(fit) << fit.error().message();
  EXPECT_LT(fit->rms_mm, noise);
  EXPECT_GT(fit->rms_mm, 0.0);
  for (const FlowCurve& c : fit->curves) {
    for (double w = c.min_width().mm(); w <= c.max_width().mm(); w += 0.01) {
      const double q = *c.FlowRate(Length::Mm(w));
      // The fitted curve lays, by the true process, a road within 2 micrometres of the ask.
      EXPECT_NEAR(TrueWidth(truth, c.thickness().mm(), kV, q), w, 0.002);
    }
  }
  ASSERT_EQ(fit->residuals.size(), 4u);
  for (const CurveResidual& r : fit->residuals) {
    EXPECT_EQ(r.points, 8);
    EXPECT_LE(r.max_abs_mm, noise * 1.5);
  }
}

TEST(Fitting, ValidRangeIsTheMeasuredFlows) {
  const std::vector<FitPoint> points = SyntheticPoints({1, 0, 0, 0.2}, kV, 5, 0.0);
  Result<FittedCurves> fit = FitFlowCurves(points, {FlowModelKind::kContinuous, 1, kV});
  ASSERT_TRUE(fit);
  for (size_t i = 0; i < 4; ++i) {
    double q_lo = 1e9, q_hi = 0;
    for (const FitPoint& p : points) {
      if (std::fabs(p.thickness.mm() - fit->curves[i].thickness().mm()) < 1e-9) {
        q_lo = std::min(q_lo, p.flow_mm3_per_s);
        q_hi = std::max(q_hi, p.flow_mm3_per_s);
      }
    }
    EXPECT_NEAR(fit->curves[i].min_flow_mm3_per_s(), q_lo, 1e-9);
    EXPECT_NEAR(fit->curves[i].max_flow_mm3_per_s(), q_hi, 1e-9);
    EXPECT_FALSE(fit->curves[i].RoadWidth(q_hi * 1.01));
  }
}

TEST(Fitting, OneThicknessFixesTheStadiumTerm) {
  std::vector<FitPoint> points;
  const Length h = Length::In(0.010);
  for (double q : {1.5, 2.0, 2.5, 3.0}) {
    points.push_back(
        {h, q, Length::Mm(TrueWidth({0.9, 0, 0.02, 1 - std::numbers::pi / 4}, h.mm(), kV, q))});
  }
  Result<FittedCurves> fit = FitFlowCurves(points, {FlowModelKind::kContinuous, 1, kV});
  ASSERT_TRUE(fit) << fit.error().message();
  EXPECT_NEAR(fit->curves[0].coefficients().k0, 0.9, 1e-9);
  EXPECT_NEAR(fit->curves[0].coefficients().c0_mm, 0.02, 1e-9);
  EXPECT_DOUBLE_EQ(fit->curves[0].coefficients().k1_per_mm, 0.0);
}

TEST(Fitting, PiecewiseRecoversALogCurve) {
  // w = a + b ln Q at each thickness, with its own a and b.
  std::vector<FitPoint> points;
  const double a[] = {0.60, 0.45, 0.40, 0.25}, b[] = {0.30, 0.28, 0.32, 0.35};
  int t = 0;
  for (double h_in : {0.005, 0.0075, 0.010, 0.015}) {
    for (double q = 0.8; q <= 3.2; q *= 1.25) {
      points.push_back({Length::In(h_in), q, Length::Mm(a[t] + b[t] * std::log(q))});
    }
    ++t;
  }
  Result<FittedCurves> fit = FitFlowCurves(points, {FlowModelKind::kPiecewiseLog, 1, kV});
  ASSERT_TRUE(fit) << fit.error().message();
  ASSERT_EQ(fit->curves.size(), 4u);
  for (size_t i = 0; i < 4; ++i) {
    const FlowCurve& c = fit->curves[i];
    ASSERT_EQ(c.knots().size(), 2u);
    for (double q = c.min_flow_mm3_per_s(); q <= c.max_flow_mm3_per_s(); q *= 1.05) {
      EXPECT_NEAR(c.RoadWidth(q)->mm(), a[i] + b[i] * std::log(q), 1e-9);
    }
  }
  EXPECT_LT(fit->rms_mm, 1e-10);
}

TEST(Fitting, PiecewiseRecoversABentLogCurve) {
  // Two logarithmic pieces that meet at the median flow, as a vendor table's do.
  std::vector<FitPoint> points;
  std::vector<double> flows;
  for (double q = 0.8; q <= 3.3; q *= 1.1) flows.push_back(q);
  const double knee = std::log(flows[(flows.size() - 1) / 2]);
  auto w_of = [&](double q) {
    const double x = std::log(q);
    return 0.5 + 0.2 * x + 0.15 * std::max(0.0, x - knee);
  };
  for (double q : flows) points.push_back({Length::In(0.010), q, Length::Mm(w_of(q))});
  Result<FittedCurves> fit = FitFlowCurves(points, {FlowModelKind::kPiecewiseLog, 2, kV});
  ASSERT_TRUE(fit) << fit.error().message();
  ASSERT_EQ(fit->curves[0].knots().size(), 3u);
  for (double q : flows) EXPECT_NEAR(fit->curves[0].RoadWidth(q)->mm(), w_of(q), 1e-6);
}

TEST(Fitting, RefusesTooFewPointsSayingHowManyAreNeeded) {
  std::vector<FitPoint> points = {{Length::In(0.005), 1.0, Length::Mm(0.35)},
                                  {Length::In(0.005), 1.5, Length::Mm(0.5)}};
  Result<FittedCurves> fit = FitFlowCurves(points, {FlowModelKind::kPiecewiseLog, 1, kV});
  ASSERT_FALSE(fit);
  EXPECT_EQ(fit.error().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(fit.error().message().find("needs at least 3 measurements"), std::string::npos)
      << fit.error().message();
  // One flow rate only: no range to be valid over.
  points = {{Length::In(0.005), 1.0, Length::Mm(0.35)},
            {Length::In(0.005), 1.0, Length::Mm(0.36)},
            {Length::In(0.005), 1.0, Length::Mm(0.34)}};
  fit = FitFlowCurves(points, {FlowModelKind::kContinuous, 1, kV});
  ASSERT_FALSE(fit);
  EXPECT_NE(fit.error().message().find("at least 2 different"), std::string::npos)
      << fit.error().message();
}

TEST(Fitting, RefusesBadValuesAndAFallingCurve) {
  EXPECT_FALSE(FitFlowCurves({}, {FlowModelKind::kContinuous, 1, kV}));
  std::vector<FitPoint> bad = {{Length::In(0.005), -1.0, Length::Mm(0.35)}};
  EXPECT_FALSE(FitFlowCurves(bad, {FlowModelKind::kContinuous, 1, kV}));
  std::vector<FitPoint> falling;
  for (double q : {1.0, 1.5, 2.0, 2.5}) {
    falling.push_back({Length::In(0.010), q, Length::Mm(1.0 - 0.1 * q)});
  }
  Result<FittedCurves> fit = FitFlowCurves(falling, {FlowModelKind::kPiecewiseLog, 1, kV});
  ASSERT_FALSE(fit);
  EXPECT_NE(fit.error().message().find("does not rise"), std::string::npos);
  EXPECT_FALSE(FitFlowCurves(falling, {FlowModelKind::kContinuous, 1, kV}));
  EXPECT_FALSE(FitFlowCurves(SyntheticPoints({1, 0, 0, 0.2}, kV, 4, 0),
                             {FlowModelKind::kPiecewiseLog, 9, kV}));
}

}  // namespace
}  // namespace fdm::calibdb
