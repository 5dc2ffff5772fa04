#include "fdm/calibdb/calibration_block.h"

#include <gtest/gtest.h>

#include <cmath>

namespace fdm::calibdb {
namespace {

TEST(CalibrationBlock, HasTheThesisBandsBottomToTop) {
  const CalibrationBlockPlan plan =
      MakeCalibrationBlockPlan({290, 50, BuildStyle::kRaster, FlowSetting::kAdjusted});
  ASSERT_EQ(plan.bands.size(), 4u);
  const int counts[] = {36, 24, 18, 12};
  const double thicknesses_in[] = {0.0050, 0.0075, 0.0100, 0.0150};
  for (size_t b = 0; b < 4; ++b) {
    EXPECT_EQ(plan.bands[b].layers, counts[b]);
    EXPECT_NEAR(plan.bands[b].thickness.in(), thicknesses_in[b], 1e-12);
    // Each band is 0.18 in tall.
    EXPECT_NEAR(plan.bands[b].layers * plan.bands[b].thickness.in(), 0.18, 1e-12);
  }
  EXPECT_NEAR(plan.size_x.in(), 1.0, 1e-12);
  EXPECT_NEAR(plan.size_y.in(), 1.0, 1e-12);
  EXPECT_NEAR(plan.size_z.in(), 0.72, 1e-12);
  EXPECT_EQ(plan.parameters.liquefier_c, 290);
  EXPECT_EQ(plan.parameters.flow, FlowSetting::kAdjusted);
}

TEST(CalibrationBlock, ListsEveryLayerWithItsTopAndThickness) {
  const CalibrationBlockPlan plan = MakeCalibrationBlockPlan({});
  ASSERT_EQ(plan.layers.size(), 36u + 24u + 18u + 12u);
  int per_band[4] = {0, 0, 0, 0};
  double z = 0.0;
  for (size_t i = 0; i < plan.layers.size(); ++i) {
    const PlannedLayer& l = plan.layers[i];
    ASSERT_GE(l.band, 0);
    ASSERT_LT(l.band, 4);
    ++per_band[l.band];
    EXPECT_NEAR(l.thickness.mm(), plan.bands[l.band].thickness.mm(), 1e-12);
    z += l.thickness.in();
    EXPECT_NEAR(l.z_top.in(), z, 1e-9) << "layer " << i;
    if (i > 0) {
      EXPECT_GE(l.band, plan.layers[i - 1].band);  // thicknesses increase upwards
      EXPECT_GT(l.z_top.mm(), plan.layers[i - 1].z_top.mm());
    }
  }
  EXPECT_EQ(per_band[0], 36);
  EXPECT_EQ(per_band[1], 24);
  EXPECT_EQ(per_band[2], 18);
  EXPECT_EQ(per_band[3], 12);
  EXPECT_NEAR(plan.layers.back().z_top.in(), 0.72, 1e-12);
  EXPECT_NEAR(plan.layers[35].z_top.in(), 0.18, 1e-12);  // top of the first band
}

TEST(CalibrationBlock, AdjustedFlowWidensOnlyTheThinLayers) {
  const CalibrationBlockPlan d =
      MakeCalibrationBlockPlan({270, 70, BuildStyle::kContour, FlowSetting::kDefault});
  const CalibrationBlockPlan a =
      MakeCalibrationBlockPlan({270, 70, BuildStyle::kContour, FlowSetting::kAdjusted});
  EXPECT_NEAR(d.bands[0].road_width.in(), 0.014, 1e-12);
  EXPECT_NEAR(d.bands[1].road_width.in(), 0.014, 1e-12);
  EXPECT_NEAR(d.bands[2].road_width.in(), 0.020, 1e-12);
  EXPECT_GT(a.bands[0].road_width.mm(), d.bands[0].road_width.mm());
  EXPECT_GT(a.bands[1].road_width.mm(), d.bands[1].road_width.mm());
  EXPECT_EQ(a.bands[2].road_width, d.bands[2].road_width);
  EXPECT_EQ(a.bands[3].road_width, d.bands[3].road_width);
}

TEST(ParameterSet, FormatsAndParsesEachOfTheThesisSets) {
  for (double tl : {270.0, 290.0}) {
    for (BuildStyle style : {BuildStyle::kContour, BuildStyle::kRaster}) {
      for (FlowSetting flow : {FlowSetting::kDefault, FlowSetting::kAdjusted}) {
        const ParameterSet set{tl, tl == 270 ? 70.0 : 50.0, style, flow};
        Result<ParameterSet> back = ParseParameterSet(FormatParameterSet(set));
        ASSERT_TRUE(back) << back.error().message();
        EXPECT_EQ(*back, set);
      }
    }
  }
  EXPECT_EQ(FormatParameterSet({290, 50, BuildStyle::kRaster, FlowSetting::kAdjusted}),
            "290/50-raster-adjusted");
}

TEST(ParameterSet, RefusesMalformedText) {
  for (const char* bad : {"", "290", "290/50", "290/50-raster", "x/50-raster-default",
                          "290/50-spiral-default", "290/50-raster-more", "290/-raster-default"}) {
    Result<ParameterSet> r = ParseParameterSet(bad);
    ASSERT_FALSE(r) << bad;
    EXPECT_EQ(r.error().code(), StatusCode::kInvalidArgument);
    EXPECT_NE(r.error().message().find("T_L/T_C-STYLE-FLOW"), std::string::npos);
  }
}

}  // namespace
}  // namespace fdm::calibdb
