// Travel ordering: every road laid once, travel shorter than the naive order, seams kept.
#include "fdm/roads/road_order.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <random>

#include "fdm/roads/layer_roads.h"
#include "roads_test_util.h"

namespace fdm::roads {
namespace {

// A grid of small squares listed in a shuffled order: islands far from their neighbours in the
// list.
std::vector<slicer::Contour> ShuffledSquares(int n, uint32_t seed) {
  std::vector<slicer::Contour> out;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j)
      out.push_back(testing::Rectangle(i * 8, j * 8, i * 8 + 5, j * 8 + 5));
  }
  std::shuffle(out.begin(), out.end(), std::mt19937(seed));
  return out;
}

LayerRoads Plan(const std::vector<slicer::Contour>& contours, int layer) {
  auto model = testing::DefaultModel();
  if (!model) return {};
  Result<LayerRoads> l = PlanLayerRoads(contours, Length::In(0.010), *model, RoadOptions{}, layer);
  EXPECT_TRUE(l.has_value());
  return l ? std::move(*l) : LayerRoads{};
}

// Each road as the sorted list of its distinct points, to compare road sets up to rotation and
// direction.
std::multiset<std::vector<std::pair<int64_t, int64_t>>> Shapes(const std::vector<Road>& roads) {
  std::multiset<std::vector<std::pair<int64_t, int64_t>>> out;
  for (const Road& r : roads) {
    std::vector<std::pair<int64_t, int64_t>> pts;
    for (GridPoint p : r.points) pts.push_back({p.x, p.y});
    std::sort(pts.begin(), pts.end());
    pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
    out.insert(pts);
  }
  return out;
}

TEST(RoadOrder, LaysEveryRoadOnceAndTravelsLessThanTheNaiveOrder) {
  const LayerRoads layer = Plan(ShuffledSquares(6, 7), 0);
  const LayerRoads* layers[] = {&layer};
  const OrderedRoads ordered = OrderRoads(layers, {0, 0});
  std::vector<Road> made, laid;
  for (const Island& i : layer.islands) made.insert(made.end(), i.roads.begin(), i.roads.end());
  for (const LaidRoad& r : ordered.roads) laid.push_back(r.road);
  EXPECT_EQ(Shapes(made), Shapes(laid));
  EXPECT_EQ(made.size(), laid.size());
  EXPECT_LT(ordered.travel_mm, 0.5 * ordered.naive_travel_mm)
      << ordered.travel_mm << " mm against " << ordered.naive_travel_mm << " mm";
  // The travel figure is the sum of the moves between the roads as laid.
  double travel = 0.0;
  GridPoint pos{0, 0};
  for (const Road& r : laid) {
    travel += DistanceMm(pos, r.points.front());
    pos = r.points.back();
  }
  EXPECT_NEAR(travel, ordered.travel_mm, 1e-6);
  EXPECT_EQ(ordered.end, pos);
}

TEST(RoadOrder, RasterRoadsAreLaidBackAndForth) {
  const LayerRoads layer = Plan({testing::Rectangle(0, 0, 30, 30)}, 0);
  const LayerRoads* layers[] = {&layer};
  const OrderedRoads ordered = OrderRoads(layers, {0, 0});
  int fills = 0, reversed = 0;
  for (size_t i = 1; i < ordered.roads.size(); ++i) {
    const Road& a = ordered.roads[i - 1].road;
    const Road& b = ordered.roads[i].road;
    if (a.kind != RoadKind::kFill || b.kind != RoadKind::kFill) continue;
    ++fills;
    if ((a.points.front().x < a.points.back().x) != (b.points.front().x < b.points.back().x)) {
      ++reversed;
    }
    EXPECT_LT(DistanceMm(a.points.back(), b.points.front()), 1.0);
  }
  EXPECT_GT(fills, 50);
  EXPECT_EQ(reversed, fills);
}

TEST(RoadOrder, PerimetersKeepTheirSeamsAndComeFirstInTheirIsland) {
  const LayerRoads layer = Plan({testing::Circle(0, 0, 10, 360)}, 5);
  const LayerRoads* layers[] = {&layer};
  const OrderedRoads ordered = OrderRoads(layers, {50000, 50000});
  ASSERT_FALSE(ordered.roads.empty());
  const Road& first = ordered.roads.front().road;
  EXPECT_EQ(first.kind, RoadKind::kPerimeter);
  EXPECT_EQ(first.points, layer.islands[0].roads[0].points);
}

}  // namespace
}  // namespace fdm::roads
