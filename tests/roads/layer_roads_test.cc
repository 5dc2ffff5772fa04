// Roads of single layers: beads inside the layer, covering it, bands not overlapping, flows from
// the model, raster directions, seams, gap fill and slivers, volume.
#include "fdm/roads/layer_roads.h"

#include <gtest/gtest.h>

#include <fmt/format.h>

#include "roads_test_util.h"

namespace fdm::roads {
namespace {

using testing::Circle;
using testing::DefaultModel;
using testing::ExpectGuarantees;
using testing::kIn;
using testing::Rectangle;
using testing::VolumeMm3;

const std::vector<Length> kThicknesses = {Length::In(0.005), Length::In(0.0075), Length::In(0.010),
                                          Length::In(0.015)};

LayerRoads Plan(const std::vector<slicer::Contour>& contours, Length h, const RoadOptions& o,
                int layer = 0) {
  auto model = DefaultModel();
  if (!model) return {};
  Result<LayerRoads> r = PlanLayerRoads(contours, h, *model, o, layer);
  EXPECT_TRUE(r.has_value()) << r.error().ToString();
  return r ? std::move(*r) : LayerRoads{};
}

std::vector<std::vector<slicer::Contour>> Shapes() {
  return {
      {Rectangle(0, 0, 20, 20)},
      {Circle(5, 5, 12.7, 400)},
      {Rectangle(0, 0, 30, 20), Circle(10, 10, 4, 200, true), Rectangle(18, 4, 26, 16, true)},
      {testing::Polygon({{0, 0}, {20, 0}, {20, 6}, {6, 6}, {6, 20}, {0, 20}})},
      {testing::Polygon({{0, 0}, {25, 3}, {4, 18}})},  // acute corners
  };
}

TEST(LayerRoads, BeadsStayInsideCoverAndDoNotOverlapOnEveryShapeAndThickness) {
  for (FillStyle fill : {FillStyle::kRaster, FillStyle::kContour}) {
    for (int perimeters : {1, 3}) {
      RoadOptions o;
      o.fill = fill;
      o.perimeters = perimeters;
      for (Length h : kThicknesses) {
        int shape = 0;
        for (const auto& contours : Shapes()) {
          for (int layer : {0, 1}) {
            const LayerRoads l = Plan(contours, h, o, layer);
            const std::string what =
                fmt::format("{} fill, {} perimeters, {:.4f} in, shape {}, layer {}",
                            FillStyleName(fill), perimeters, h.in(), shape, layer);
            ExpectGuarantees(contours, l, what.c_str());
          }
          ++shape;
        }
      }
    }
  }
}

TEST(LayerRoads, EveryRoadsFlowIsTheModelsAnswerForItsThicknessAndWidth) {
  auto model = DefaultModel();
  ASSERT_TRUE(model);
  for (Length h : kThicknesses) {
    Result<LayerRoads> l = PlanLayerRoads(Shapes()[2], h, *model, RoadOptions{}, 3);
    ASSERT_TRUE(l) << l.error().ToString();
    size_t roads = 0;
    for (const Island& i : l->islands) {
      for (const Road& r : i.roads) {
        Result<double> q = model->FlowRate(h, Length::Mm(r.width_mm));
        ASSERT_TRUE(q) << q.error().ToString();
        EXPECT_DOUBLE_EQ(r.flow_mm3_per_s, *q);
        EXPECT_NEAR(r.pitch_mm, *q / (model->HeadSpeedMmPerS() * h.mm()), 1e-12);
        ++roads;
      }
    }
    EXPECT_GT(roads, 10u);
  }
}

TEST(LayerRoads, DepositedVolumeIsTheLayersVolumeWithinTwoPercent) {
  for (Length h : kThicknesses) {
    for (const auto& contours : {Shapes()[0], Shapes()[1], Shapes()[2]}) {
      const LayerRoads l = Plan(contours, h, RoadOptions{});
      const double expected = l.area_mm2 * h.mm();
      EXPECT_NEAR(VolumeMm3(l), expected, 0.02 * expected) << h.in() << " in";
    }
  }
}

TEST(LayerRoads, RasterRunsAlongXOnEvenLayersAndAlongYOnOddOnes) {
  const std::vector<slicer::Contour> square = {Rectangle(0, 0, 20, 20)};
  for (int layer : {0, 1, 2, 7}) {
    const LayerRoads l = Plan(square, Length::In(0.010), RoadOptions{}, layer);
    size_t fills = 0;
    for (const Road& r : l.islands.at(0).roads) {
      if (r.kind != RoadKind::kFill) continue;
      ++fills;
      ASSERT_EQ(r.points.size(), 2u);
      const bool along_x = r.points[0].y == r.points[1].y;
      const bool along_y = r.points[0].x == r.points[1].x;
      EXPECT_TRUE(layer % 2 == 0 ? along_x : along_y) << "layer " << layer;
    }
    EXPECT_GT(fills, 30u);
  }
}

TEST(LayerRoads, SeamsOfConsecutiveLayersDoNotStack) {
  const std::vector<slicer::Contour> disc = {Circle(0, 0, 10, 360)};
  GridPoint previous;
  for (int layer = 0; layer < 12; ++layer) {
    const LayerRoads l = Plan(disc, Length::In(0.005), RoadOptions{}, layer);
    const Road& outer = l.islands.at(0).roads.at(0);
    ASSERT_EQ(outer.kind, RoadKind::kPerimeter);
    if (layer > 0) {
      EXPECT_GT(DistanceMm(outer.points.front(), previous), 2 * outer.width_mm);
    }
    previous = outer.points.front();
  }
}

TEST(LayerRoads, PerimetersSitOnePitchApartWithTheOuterBeadOnTheContour) {
  RoadOptions o;
  o.perimeters = 3;
  const LayerRoads l = Plan({Rectangle(0, 0, 20, 20)}, Length::In(0.005), o);
  const auto& roads = l.islands.at(0).roads;
  ASSERT_GE(roads.size(), 3u);
  const double w = roads[0].width_mm, p = std::round(roads[0].pitch_mm * 1000) / 1000;
  for (int k = 0; k < 3; ++k) {
    int64_t min_x = INT64_MAX;
    for (GridPoint q : roads[k].points) min_x = std::min(min_x, q.x);
    EXPECT_NEAR(FromGrid(min_x), w / 2 + k * p, 0.0011) << "perimeter " << k;
  }
}

TEST(LayerRoads, GapNarrowerThanTheStandardRoadGetsACalibratedNarrowerRoad) {
  // A 0.45 mm wide strip: narrower than the standard 0.508 mm bead, wider than the narrowest
  // calibrated one (0.012 in = 0.3048 mm at this thickness).
  auto model = DefaultModel();
  ASSERT_TRUE(model);
  const Length h = Length::In(0.005);
  const std::vector<slicer::Contour> strip = {Rectangle(0, 0, 15, 0.45)};
  const LayerRoads l = Plan(strip, h, RoadOptions{});
  Result<slicer::WidthRange> range = model->RoadWidthRange(h);
  ASSERT_TRUE(range);
  size_t gap_roads = 0;
  for (const Road& r : l.islands.at(0).roads) {
    EXPECT_EQ(r.kind, RoadKind::kGapFill);
    EXPECT_GE(r.width_mm, range->min.mm() - 1e-9);
    EXPECT_NEAR(r.width_mm, 0.45, 0.01);  // the bead is as wide as the strip
    EXPECT_GT(r.LengthMm(), 14.0);
    ++gap_roads;
  }
  EXPECT_EQ(gap_roads, 1u);
  EXPECT_TRUE(l.slivers.empty());
  ExpectGuarantees(strip, l, "strip");
}

TEST(LayerRoads, SliverNarrowerThanTheNarrowestCalibratedRoadIsReportedWithItsPlace) {
  // A 0.2 mm fin on a block: no calibrated road (0.3048 mm and up) fits it.
  const std::vector<slicer::Contour> shape = {testing::Polygon(
      {{0, 0}, {10, 0}, {10, 10}, {5.1, 10}, {5.1, 16}, {4.9, 16}, {4.9, 10}, {0, 10}})};
  const LayerRoads l = Plan(shape, Length::In(0.005), RoadOptions{});
  ASSERT_FALSE(l.slivers.empty());
  const Sliver* fin = nullptr;
  for (const Sliver& s : l.slivers) {
    if (s.centroid_mm.y > 10.5) fin = &s;
  }
  ASSERT_NE(fin, nullptr);
  EXPECT_NEAR(fin->area_mm2, 0.2 * 6.0, 0.15);
  EXPECT_NEAR(fin->centroid_mm.x, 5.0, 0.05);
  EXPECT_NEAR(fin->centroid_mm.y, 13.0, 0.5);
  EXPECT_NEAR(fin->width_mm, 0.2, 0.05);
  EXPECT_GE(l.sliver_area_mm2, fin->area_mm2);
}

TEST(LayerRoads, RoadWidthOutsideTheCalibratedRangeIsRefusedNamingIt) {
  auto model = DefaultModel();
  ASSERT_TRUE(model);
  RoadOptions o;
  o.road_width = Length::In(0.060);
  Result<LayerRoads> l = PlanLayerRoads(Shapes()[0], Length::In(0.005), *model, o, 0);
  ASSERT_FALSE(l);
  EXPECT_EQ(l.error().code(), StatusCode::kOutOfRange);
  EXPECT_NE(l.error().message().find("1.5240mm"), std::string::npos) << l.error().message();
  Result<LayerRoads> uncalibrated =
      PlanLayerRoads(Shapes()[0], Length::In(0.006), *model, RoadOptions{}, 0);
  ASSERT_FALSE(uncalibrated);
  EXPECT_EQ(uncalibrated.error().code(), StatusCode::kNotFound);
}

TEST(LayerRoads, PartInsideAVoidIsAnIslandOfItsOwn) {
  const std::vector<slicer::Contour> nested = {
      Rectangle(0, 0, 30, 30), Rectangle(5, 5, 25, 25, true), Rectangle(10, 10, 20, 20)};
  const LayerRoads l = Plan(nested, Length::In(0.010), RoadOptions{});
  EXPECT_EQ(l.islands.size(), 2u);
  EXPECT_NEAR(l.area_mm2, 900 - 400 + 100, 1e-6);
  ExpectGuarantees(nested, l, "nested");
}

}  // namespace
}  // namespace fdm::roads
