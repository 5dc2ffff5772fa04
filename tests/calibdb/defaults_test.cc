#include "fdm/calibdb/defaults.h"

#include <gtest/gtest.h>

#include <numbers>

#include "fdm/calibdb/calibration_block.h"

namespace fdm::calibdb {
namespace {

TEST(Defaults, AreTheStadiumRoadOverTheVendorLimits) {
  const std::vector<FlowCurve> curves = DefaultCurves();
  ASSERT_EQ(curves.size(), 4u);
  const std::vector<Length> block = CalibrationBlockThicknesses();
  const double v = Length::In(0.8).mm();
  for (size_t i = 0; i < curves.size(); ++i) {
    const FlowCurve& c = curves[i];
    EXPECT_EQ(c.kind(), FlowModelKind::kContinuous);
    EXPECT_NEAR(c.thickness().mm(), block[i].mm(), 1e-12);
    EXPECT_NEAR(c.head_speed_mm_per_s(), v, 1e-12);
    EXPECT_NEAR(c.max_width().in(), 0.040, 1e-12);
    EXPECT_NEAR(c.min_width().in(), std::max(0.012, c.thickness().in()), 1e-12);
    // Q = v (w h - (1 - pi/4) h^2).
    const double h = c.thickness().mm(), w = Length::In(0.020).mm();
    EXPECT_NEAR(*c.FlowRate(Length::Mm(w)), v * (w * h - (1 - std::numbers::pi / 4) * h * h),
                1e-12);
  }
}

TEST(Defaults, StandardSettingLaysTheStandardRoad) {
  // The one setting where the thesis found the vendor's table right: 0.010 in layer,
  // 0.020 in road at 270/70 C and 0.8 in/s. About 2.34 mm3/s.
  const std::vector<FlowCurve> curves = DefaultCurves();
  const FlowCurve& c = curves[2];
  ASSERT_NEAR(c.thickness().in(), 0.010, 1e-12);
  Result<double> q = c.FlowRate(Length::In(0.020));
  ASSERT_TRUE(q);
  EXPECT_NEAR(*q, 2.340, 0.001);
  EXPECT_NEAR(c.RoadWidth(*q)->in(), 0.020, 1e-12);
}

TEST(Defaults, DescribeTheMachineNozzleAndProfile) {
  EXPECT_EQ(DefaultMachine().max_liquefier_c, 300);
  EXPECT_EQ(DefaultMachine().max_chamber_c, 70);
  EXPECT_NEAR(DefaultMachine().envelope_z.in(), 10, 1e-12);
  EXPECT_NEAR(DefaultNozzle().tip_diameter.in(), 0.012, 1e-12);
  EXPECT_NEAR(DefaultNozzle().min_layer.in(), 0.004, 1e-12);
  EXPECT_NEAR(DefaultNozzle().max_layer.in(), 0.016, 1e-12);
  const ProfileSpec p = DefaultProfileSpec();
  EXPECT_EQ(p.name, kDefaultProfileName);
  EXPECT_EQ(p.liquefier_c, 270);
  EXPECT_EQ(p.chamber_c, 70);
  EXPECT_NEAR(p.head_speed_mm_per_s, 20.32, 1e-12);
}

}  // namespace
}  // namespace fdm::calibdb
