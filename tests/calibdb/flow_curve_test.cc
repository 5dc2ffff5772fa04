#include "fdm/calibdb/flow_curve.h"

#include <gtest/gtest.h>

#include <cmath>

#include "fdm/calibdb/defaults.h"

namespace fdm::calibdb {
namespace {

constexpr double kV = 20.32;  // 0.8 in/s

// A vendor-style table: three logarithmic pieces.
FlowCurve VendorTable() {
  std::vector<FlowKnot> knots = {{0.8, 0.30}, {1.2, 0.42}, {1.9, 0.60}, {3.0, 0.90}};
  Result<FlowCurve> c =
      FlowCurve::PiecewiseLog(Length::In(0.005), kV, knots, Length::Mm(0.30), Length::Mm(0.90));
  EXPECT_TRUE(c) << c.error().message();
  return *c;
}

FlowCurve Continuous(double h_in) {
  Result<FlowCurve> c = FlowCurve::Continuous(Length::In(h_in), kV, {0.95, 0.4, 0.01, 0.2},
                                              Length::Mm(0.35), Length::Mm(1.0));
  EXPECT_TRUE(c) << c.error().message();
  return *c;
}

void ExpectMonotoneAndRoundTrips(const FlowCurve& c) {
  double last_q = 0.0;
  for (int i = 0; i <= 400; ++i) {
    const double w = c.min_width().mm() + (c.max_width().mm() - c.min_width().mm()) * i / 400.0;
    Result<double> q = c.FlowRate(Length::Mm(w));
    ASSERT_TRUE(q) << q.error().message();
    if (i > 0) {
      EXPECT_GT(*q, last_q) << "not increasing at width " << w;
    }
    last_q = *q;
    Result<Length> back = c.RoadWidth(*q);
    ASSERT_TRUE(back) << back.error().message();
    EXPECT_NEAR(back->mm(), w, 1e-9);
  }
  for (int i = 0; i <= 100; ++i) {
    const double q = c.min_flow_mm3_per_s() *
                     std::pow(c.max_flow_mm3_per_s() / c.min_flow_mm3_per_s(), i / 100.0);
    Result<Length> w = c.RoadWidth(q);
    ASSERT_TRUE(w);
    EXPECT_NEAR(*c.FlowRate(*w), q, 1e-9 * q);
  }
}

TEST(FlowCurve, PiecewiseLogInterpolatesLogarithmicallyBetweenKnots) {
  const FlowCurve c = VendorTable();
  // At the knots exactly, and halfway in ln Q between two knots, halfway in width.
  EXPECT_NEAR(c.RoadWidth(1.2)->mm(), 0.42, 1e-12);
  EXPECT_NEAR(c.RoadWidth(std::sqrt(1.2 * 1.9))->mm(), 0.51, 1e-12);
  EXPECT_NEAR(*c.FlowRate(Length::Mm(0.51)), std::sqrt(1.2 * 1.9), 1e-12);
  EXPECT_DOUBLE_EQ(c.min_flow_mm3_per_s(), 0.8);
  EXPECT_DOUBLE_EQ(c.max_flow_mm3_per_s(), 3.0);
}

TEST(FlowCurve, PiecewiseInverseIsMonotoneAndRoundTrips) {
  ExpectMonotoneAndRoundTrips(VendorTable());
}

TEST(FlowCurve, ContinuousInverseIsMonotoneAndRoundTrips) {
  for (double h : {0.005, 0.0075, 0.010, 0.015}) ExpectMonotoneAndRoundTrips(Continuous(h));
}

TEST(FlowCurve, ContinuousFollowsVolumeConservation) {
  // Pure volume conservation: Q = w h v.
  Result<FlowCurve> c =
      FlowCurve::Continuous(Length::Mm(0.25), kV, {1, 0, 0, 0}, Length::Mm(0.3), Length::Mm(1.0));
  ASSERT_TRUE(c);
  EXPECT_NEAR(*c->FlowRate(Length::Mm(0.5)), 0.5 * 0.25 * kV, 1e-12);
}

TEST(FlowCurve, RequestsOutsideTheRangeFailNamingTheRange) {
  const FlowCurve c = VendorTable();
  Result<double> q = c.FlowRate(Length::Mm(0.95));
  ASSERT_FALSE(q);
  EXPECT_EQ(q.error().code(), StatusCode::kOutOfRange);
  EXPECT_NE(q.error().message().find("0.3000mm"), std::string::npos) << q.error().message();
  EXPECT_NE(q.error().message().find("0.9000mm"), std::string::npos) << q.error().message();
  EXPECT_NE(q.error().message().find("0.0050in"), std::string::npos) << q.error().message();
  EXPECT_FALSE(c.FlowRate(Length::Mm(0.2999)));
  Result<Length> w = c.RoadWidth(3.1);
  ASSERT_FALSE(w);
  EXPECT_EQ(w.error().code(), StatusCode::kOutOfRange);
  EXPECT_NE(w.error().message().find("0.8mm3/s to 3mm3/s"), std::string::npos)
      << w.error().message();
  EXPECT_FALSE(c.RoadWidth(0.79));
  // The ends themselves are inside.
  EXPECT_TRUE(c.FlowRate(Length::Mm(0.30)));
  EXPECT_TRUE(c.FlowRate(Length::Mm(0.90)));
}

TEST(FlowCurve, RefusesTablesThatCannotBeInverted) {
  const Length h = Length::In(0.005), lo = Length::Mm(0.3), hi = Length::Mm(0.5);
  EXPECT_FALSE(FlowCurve::PiecewiseLog(h, kV, {{1, 0.3}}, lo, hi));
  // Width falls between knots.
  Result<FlowCurve> r = FlowCurve::PiecewiseLog(h, kV, {{1, 0.3}, {2, 0.5}, {3, 0.45}}, lo, hi);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message().find("could not be inverted"), std::string::npos);
  EXPECT_FALSE(FlowCurve::PiecewiseLog(h, kV, {{2, 0.3}, {1, 0.5}}, lo, hi));
  EXPECT_FALSE(FlowCurve::PiecewiseLog(h, kV, {{0, 0.3}, {1, 0.5}}, lo, hi));
  EXPECT_FALSE(FlowCurve::PiecewiseLog(h, kV, {{1, 0.3}, {NAN, 0.5}}, lo, hi));
  // The range reaches past the knots: that would be extrapolation.
  r = FlowCurve::PiecewiseLog(h, kV, {{1, 0.3}, {2, 0.5}}, lo, Length::Mm(0.6));
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message().find("beyond the table's knots"), std::string::npos);
  // Continuous: width must rise with flow, and every width need a positive flow.
  EXPECT_FALSE(FlowCurve::Continuous(h, kV, {-1, 0, 0, 0}, lo, hi));
  EXPECT_FALSE(FlowCurve::Continuous(h, kV, {1, 0, 0.4, 0}, lo, hi));
  EXPECT_FALSE(FlowCurve::Continuous(h, kV, {1, 0, 0, 0}, hi, lo));
  EXPECT_FALSE(FlowCurve::Continuous(Length::Mm(0), kV, {1, 0, 0, 0}, lo, hi));
  EXPECT_FALSE(FlowCurve::Continuous(h, 0.0, {1, 0, 0, 0}, lo, hi));
}

TEST(FlowCurve, PiecewiseTableCarriedToAnotherThicknessKeepsItsCrossSection) {
  const FlowCurve c = VendorTable();
  const double q = 1.5;
  const double w = c.WidthMm(q);
  EXPECT_NEAR(c.WidthAtThicknessMm(Length::In(0.010), q), w * 0.5, 1e-12);
  EXPECT_NEAR(c.WidthAtThicknessMm(c.thickness(), q), w, 1e-12);
}

TEST(FlowCurve, ParsesModelNames) {
  EXPECT_EQ(*ParseFlowModelKind("continuous"), FlowModelKind::kContinuous);
  EXPECT_EQ(*ParseFlowModelKind("piecewise"), FlowModelKind::kPiecewiseLog);
  EXPECT_EQ(*ParseFlowModelKind(FlowModelKindName(FlowModelKind::kPiecewiseLog)),
            FlowModelKind::kPiecewiseLog);
  EXPECT_FALSE(ParseFlowModelKind("cubic"));
}

// A width just outside the range prints with enough digits to differ from the bound it passed.
TEST(FlowCurve, ARangeMessageShowsTheWidthAndTheBoundApart) {
  Result<FlowCurve> c = FlowCurve::Continuous(Length::In(0.005), 20.32, {1, 0, 0, 0},
                                              Length::In(0.014045), Length::In(0.030));
  ASSERT_TRUE(c) << c.error().message();
  Result<double> q = c->FlowRate(Length::Mm(0.3556));
  ASSERT_FALSE(q);
  EXPECT_NE(q.error().message().find("road width 0.01400in (0.35560mm) is outside the range "
                                     "0.01405in (0.35674mm)"),
            std::string::npos)
      << q.error().message();
}

}  // namespace
}  // namespace fdm::calibdb
