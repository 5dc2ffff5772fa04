// Roads on every layer of real slicer plans: the guarantees on each layer, the volume of the
// whole build against the parts' volume, and boundary roads that agree where regions of
// different thickness meet (side by side at one z, and one region across a thickness change).
#include <gtest/gtest.h>

#include <cmath>

#include "fdm/calibdb/calibration_block.h"
#include "fdm/mesh/mesh_generators.h"
#include "fdm/roads/layer_roads.h"
#include "fdm/slicer/build_layout.h"
#include "fdm/slicer/build_plan.h"
#include "fdm/slicer/slab_decomposition.h"
#include "roads_test_util.h"

namespace fdm::roads {
namespace {

using testing::kIn;

mesh::PreparedMesh Prepare(const mesh::Mesh& m, const std::string& name) {
  Result<mesh::PreparedMesh> p = mesh::PrepareMesh(m, name);
  EXPECT_TRUE(p.has_value());
  return p ? std::move(*p) : mesh::PreparedMesh{};
}

struct Sliced {
  slicer::Build build;
  slicer::BuildPlan plan;
};

// Places the parts at the given corners, slices them by `method` with the thesis' parameters.
Sliced Slice(std::vector<std::pair<mesh::Mesh, mesh::Vec3>> parts, slicer::SlicingMethod method) {
  std::vector<slicer::PartPlacement> placements;
  for (auto& [m, corner] : parts) placements.push_back({"part", Prepare(m, "part"), corner});
  Result<slicer::Build> build = slicer::LayOutBuild(std::move(placements));
  EXPECT_TRUE(build.has_value()) << build.error().ToString();
  if (!build) return {};
  Result<slicer::SlabDecomposition> slabs = slicer::DecomposeIntoSlabs(build->mesh, {});
  EXPECT_TRUE(slabs.has_value());
  if (!slabs) return {};
  Result<slicer::BuildPlan> plan =
      slicer::PlanLayers(build->mesh, *slabs, method, build->shell_part);
  EXPECT_TRUE(plan.has_value());
  if (!plan) return {};
  return {std::move(*build), std::move(*plan)};
}

double PartsVolumeMm3(const slicer::Build& build) {
  double v = 0.0;
  for (const mesh::Shell& s : build.mesh.shells.shells) v += s.volume_mm3;
  return v;
}

// Lays and checks the roads of every layer; returns the volume of all of them.
double LayAndCheckEveryLayer(const slicer::BuildPlan& plan, const RoadOptions& options) {
  auto model = testing::DefaultModel();
  if (!model) return 0.0;
  double volume = 0.0;
  for (size_t s = 0; s < plan.steps.size(); ++s) {
    for (const slicer::LayerRef& ref : plan.steps[s].layers) {
      const slicer::Layer& layer = plan.regions[ref.region].layers[ref.layer];
      Result<LayerRoads> roads = PlanLayerRoads(layer.contours, Length::Mm(layer.thickness_mm),
                                                *model, options, static_cast<int>(s));
      EXPECT_TRUE(roads.has_value()) << roads.error().ToString();
      if (!roads) continue;
      const std::string what = "step " + std::to_string(s) + " z " +
                               std::to_string(layer.z_top_mm) + " region " +
                               std::to_string(ref.region);
      testing::ExpectGuarantees(layer.contours, *roads, what.c_str());
      volume += testing::VolumeMm3(*roads);
    }
  }
  return volume;
}

TEST(PlanRoads, SphereAndBlockEveryLayerHoldsAndVolumeIsWithinTwoPercent) {
  std::vector<std::pair<mesh::Mesh, mesh::Vec3>> parts;
  parts.push_back({mesh::MakeSphere({0, 0, 0}, kIn / 2, 20000), {0, 0, 0}});
  parts.push_back({mesh::MakeBlock({0, 0, 0}, {kIn, kIn, kIn}), {1.25 * kIn, 0, 0}});
  const Sliced s = Slice(std::move(parts), slicer::SlicingMethod::kLocal);
  const double expected = PartsVolumeMm3(s.build);
  const double laid = LayAndCheckEveryLayer(s.plan, RoadOptions{});
  EXPECT_NEAR(laid, expected, 0.02 * expected) << "laid " << laid << " mm3 of " << expected;
}

// The outer perimeter's bead edges: the extreme x and y of its points, moved out by half its
// width.
struct BeadEdges {
  double x_min = 0, x_max = 0, y_min = 0, y_max = 0;
};

BeadEdges OuterEdges(const LayerRoads& l) {
  BeadEdges e;
  const Road& outer = l.islands.at(0).roads.at(0);
  EXPECT_EQ(outer.kind, RoadKind::kPerimeter);
  int64_t x0 = INT64_MAX, x1 = INT64_MIN, y0 = INT64_MAX, y1 = INT64_MIN;
  for (GridPoint p : outer.points) {
    x0 = std::min(x0, p.x);
    x1 = std::max(x1, p.x);
    y0 = std::min(y0, p.y);
    y1 = std::max(y1, p.y);
  }
  const double h = outer.width_mm / 2;
  return {FromGrid(x0) - h, FromGrid(x1) + h, FromGrid(y0) - h, FromGrid(y1) + h};
}

TEST(PlanRoads, NeighboursOfDifferentThicknessAtOneZShareTheirBoundaryWithin1um) {
  // A 20 mm block (flat top: thick layers) against a prism with a sloped top (thin layers),
  // sharing the face x = 20 mm.
  std::vector<std::pair<mesh::Mesh, mesh::Vec3>> parts;
  parts.push_back({mesh::MakeBlock({0, 0, 0}, {20, 20, 20}), {0, 0, 0}});
  parts.push_back({mesh::MakeExtrusionXZ({{0, 0}, {20, 0}, {20, 10}, {0, 20}}, 0, 20), {20, 0, 0}});
  const Sliced s = Slice(std::move(parts), slicer::SlicingMethod::kLocal);
  auto model = testing::DefaultModel();
  ASSERT_TRUE(model);
  int compared = 0;
  for (const slicer::MachineStep& step : s.plan.steps) {
    const slicer::Layer* block = nullptr;
    const slicer::Layer* prism = nullptr;
    for (const slicer::LayerRef& ref : step.layers) {
      const slicer::Region& r = s.plan.regions[ref.region];
      (r.part == 0 ? block : prism) = &r.layers[ref.layer];
    }
    // Below the slope both are thick; compare where the prism is thin.
    if (!block || !prism || block->thickness_mm < prism->thickness_mm * 2) continue;
    Result<LayerRoads> a =
        PlanLayerRoads(block->contours, Length::Mm(block->thickness_mm), *model, RoadOptions{}, 0);
    Result<LayerRoads> b =
        PlanLayerRoads(prism->contours, Length::Mm(prism->thickness_mm), *model, RoadOptions{}, 0);
    ASSERT_TRUE(a && b);
    // Near its top the prism is a strip too narrow for a perimeter (it gets gap fill).
    if (b->islands.at(0).roads.at(0).kind != RoadKind::kPerimeter) continue;
    const BeadEdges ea = OuterEdges(*a), eb = OuterEdges(*b);
    EXPECT_NEAR(ea.x_max, 20.0, 0.001) << "block at z " << step.z_mm;
    EXPECT_NEAR(eb.x_min, 20.0, 0.001) << "prism at z " << step.z_mm;
    EXPECT_NEAR(ea.x_max, eb.x_min, 0.001);
    EXPECT_NEAR(ea.y_min, eb.y_min, 0.001);
    EXPECT_NEAR(ea.y_max, eb.y_max, 0.001);
    ++compared;
  }
  EXPECT_GT(compared, 20);
}

TEST(PlanRoads, OneRegionAcrossAThicknessChangeKeepsItsBoundaryWithin1um) {
  // The calibration block: bands of 0.0050, 0.0075, 0.0100 and 0.0150 in over one square
  // section, the thin bands at 0.014 in roads and the thick ones at 0.020 in.
  const calibdb::CalibrationBlockPlan block = calibdb::MakeCalibrationBlockPlan({});
  auto model = testing::DefaultModel();
  ASSERT_TRUE(model);
  RoadOptions options;
  for (const calibdb::LayerBand& band : block.bands) {
    options.width_by_thickness.push_back({band.thickness, band.road_width});
  }
  const std::vector<slicer::Contour> square = {
      testing::Rectangle(0, 0, block.size_x.mm(), block.size_y.mm())};
  std::vector<BeadEdges> edges;
  std::vector<double> widths;
  for (const calibdb::LayerBand& band : block.bands) {
    Result<LayerRoads> l = PlanLayerRoads(square, band.thickness, *model, options, 0);
    ASSERT_TRUE(l) << l.error().ToString();
    edges.push_back(OuterEdges(*l));
    widths.push_back(l->islands[0].roads[0].width_mm);
  }
  ASSERT_EQ(edges.size(), 4u);
  EXPECT_NE(widths[0], widths[3]);  // the check means something only if the widths differ
  for (size_t i = 1; i < edges.size(); ++i) {
    EXPECT_NEAR(edges[i].x_min, edges[i - 1].x_min, 0.001) << "band " << i;
    EXPECT_NEAR(edges[i].x_max, edges[i - 1].x_max, 0.001) << "band " << i;
    EXPECT_NEAR(edges[i].y_min, edges[i - 1].y_min, 0.001) << "band " << i;
    EXPECT_NEAR(edges[i].y_max, edges[i - 1].y_max, 0.001) << "band " << i;
  }
  EXPECT_NEAR(edges[0].x_min, 0.0, 0.001);
  EXPECT_NEAR(edges[0].x_max, block.size_x.mm(), 0.001);
}

}  // namespace
}  // namespace fdm::roads
