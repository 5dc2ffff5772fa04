// Local-split slicing (a thin exterior band, a thick interior; docs/METHOD.md, section 9) on the
// sphere-and-block build and the thesis' demo builds: on every thin layer the band and the thick
// interior over it are disjoint and together the section local slicing lays there; no interior
// lies outside a thin layer it spans (over air); the thin layers are local slicing's own, so the
// exterior keeps its cusp; every road group's thickness is its layers' own, the interior's at the
// z step where its thick layer ends; the material laid is within 2 % of the mesh.
#include <gtest/gtest.h>

#include "fdm/mesh/mesh_generators.h"
#include "fdm/pipeline/pipeline.h"
#include "fdm/pipeline/report.h"
#include "fdm/slicer/split_layers.h"
#include "pipeline_test_util.h"

namespace fdm::pipeline {
namespace {

using slicer::LayerRole;
using slicer::SlicingMethod;

const MethodResult* Find(const JobResult& r, SlicingMethod method) {
  for (const MethodResult& m : r.methods) {
    if (m.report.method == method) return &m;
  }
  return nullptr;
}

// The split plan against local slicing's, region by region and layer by layer.
void ExpectSplitHolds(const slicer::BuildPlan& local, const slicer::BuildPlan& split) {
  ASSERT_EQ(local.regions.size(), split.regions.size());
  uint32_t interiors = 0;
  for (size_t i = 0; i < split.regions.size(); ++i) {
    const slicer::Region& s = split.regions[i];
    const slicer::Region& l = local.regions[i];
    SCOPED_TRACE(::testing::Message() << "region " << i << " from z " << s.z_lo_mm);
    const slicer::SplitCheck c = slicer::CheckRegionSplit(s, l);
    EXPECT_EQ(c.thin_layers, l.layers.size());
    EXPECT_LE(c.overlap_mm2, 1e-9 * c.whole_mm2);
    EXPECT_LE(c.uncovered_mm2, 1e-9 * c.whole_mm2);
    EXPECT_LE(c.interior_over_air_mm2, 1e-9 * c.whole_mm2);
    EXPECT_LE(c.band_outside_mm2, 1e-9 * c.whole_mm2);
    interiors += c.interior_layers;
    // The exterior is laid as local slicing lays it: the same thin layers, so the same cusp.
    size_t k = 0;
    for (const slicer::Layer& layer : s.layers) {
      if (layer.role == LayerRole::kInterior) {
        // At the top of a thin layer of its span, thicker than it, a whole number of them.
        const slicer::Layer& below = s.layers[&layer - s.layers.data() - 1];
        EXPECT_EQ(below.tick, layer.tick);
        EXPECT_GT(layer.thickness_mm, below.thickness_mm);
        const double n = layer.thickness_mm / below.thickness_mm;
        EXPECT_NEAR(n, std::round(n), 1e-9);
        continue;
      }
      ASSERT_LT(k, l.layers.size());
      EXPECT_EQ(layer.tick, l.layers[k].tick);
      EXPECT_EQ(layer.thickness_mm, l.layers[k].thickness_mm);
      ++k;
    }
    EXPECT_EQ(s.worst_cusp_mm, l.worst_cusp_mm);
  }
  EXPECT_GT(interiors, 0u);
  EXPECT_EQ(split.summary.worst_cusp_reachable_mm, local.summary.worst_cusp_reachable_mm);
  EXPECT_LT(split.summary.area_passes_mm2, local.summary.area_passes_mm2);
}

// Every group of a z step is laid at its layers' own thickness, and a thick interior at the step
// where its thick layer ends.
void ExpectGroupsAtTheirLayersThickness(const MethodResult& m) {
  uint32_t interiors = 0;
  for (const StepRoads& step : m.steps) {
    for (const RoadGroup& g : step.groups) {
      for (const slicer::LayerRef& ref : g.layers) {
        const slicer::Layer& layer = m.plan.regions[ref.region].layers[ref.layer];
        EXPECT_DOUBLE_EQ(g.thickness_mm, layer.thickness_mm);
        EXPECT_DOUBLE_EQ(step.z_mm, layer.z_top_mm);
        if (layer.role == LayerRole::kInterior) ++interiors;
      }
    }
  }
  uint32_t planned = 0;
  for (const slicer::Region& r : m.plan.regions) {
    for (const slicer::Layer& l : r.layers) planned += l.role == LayerRole::kInterior;
  }
  EXPECT_EQ(interiors, planned);
}

Job BuildOf(std::vector<JobPart> parts, const slicer::FlowModel* model) {
  Job job;
  job.parts = std::move(parts);
  job.methods = {SlicingMethod::kUniform, SlicingMethod::kConventional, SlicingMethod::kLocal,
                 SlicingMethod::kLocalSplit};
  job.profile = testing::DefaultProfile();
  job.flow = model;
  job.roads = model != nullptr;
  job.threads = 2;
  return job;
}

TEST(LocalSplit, SphereAndBlockSplitHoldsOnEveryLayerAndSavesThirtyEightPointsOfAreaPasses) {
  auto model = testing::DefaultModel();
  ASSERT_TRUE(model);
  // As `fdmctl generate sphere --size 1in` and `block --size 1in` write them: binary STL in
  // millimetres, so every coordinate a float.
  const double r_mm = 0.5 * 25.4;
  auto as_stl = [](mesh::Mesh m) {
    for (mesh::Vec3& v : m.vertices) {
      v = {static_cast<float>(v.x), static_cast<float>(v.y), static_cast<float>(v.z)};
    }
    return m;
  };
  Result<JobResult> r = RunJob(
      BuildOf({{"sphere", "", as_stl(mesh::MakeSphere({0, 0, r_mm}, r_mm, 5000)), std::nullopt},
               {"block", "", as_stl(mesh::MakeBlock({-r_mm, -r_mm, 0}, {r_mm, r_mm, 2 * r_mm})),
                std::nullopt}},
              model.get()));
  ASSERT_TRUE(r) << r.error().ToString();
  const MethodResult* local = Find(*r, SlicingMethod::kLocal);
  const MethodResult* split = Find(*r, SlicingMethod::kLocalSplit);
  ASSERT_TRUE(local && split);
  ExpectSplitHolds(local->plan, split->plan);
  ExpectGroupsAtTheirLayersThickness(*split);
  EXPECT_EQ(testing::ExpectEveryLayersRoadsHold(*split, *model), split->plan.summary.layers);
  EXPECT_NEAR(split->report.volume_mm3, r->parts_volume_mm3, 0.02 * r->parts_volume_mm3);
  for (const slicer::PartSummary& p : split->plan.summary.parts) {
    EXPECT_NEAR(p.deposited_volume_mm3, p.mesh_volume_mm3, 0.02 * p.mesh_volume_mm3);
  }
  std::optional<MethodComparison> c = CompareMethods(*r);
  ASSERT_TRUE(c && c->split);
  EXPECT_GE(c->split->area_points_conventional, 38.0)
      << "area-passes, percent of uniform: conventional " << c->area_pct[1] << ", local "
      << c->area_pct[2] << ", local-split " << c->split->area_pct;
  EXPECT_GT(c->split->time_points_local, 0.0);
}

TEST(LocalSplit, DemoBuildsSplitHoldsOnEveryLayer) {
  for (int build = 1; build <= 3; ++build) {
    SCOPED_TRACE("build " + std::to_string(build));
    std::vector<JobPart> parts;
    if (build != 2) parts.push_back({"A", "", mesh::MakeDemoPartA(64), std::nullopt});
    if (build != 1) parts.push_back({"B", "", mesh::MakeDemoPartB(64), std::nullopt});
    Result<JobResult> r = RunJob(BuildOf(std::move(parts), nullptr));
    ASSERT_TRUE(r) << r.error().ToString();
    const MethodResult* local = Find(*r, SlicingMethod::kLocal);
    const MethodResult* split = Find(*r, SlicingMethod::kLocalSplit);
    ASSERT_TRUE(local && split);
    ExpectSplitHolds(local->plan, split->plan);
    for (const slicer::PartSummary& p : split->plan.summary.parts) {
      EXPECT_NEAR(p.deposited_volume_mm3, p.mesh_volume_mm3, 0.02 * p.mesh_volume_mm3);
    }
  }
}

}  // namespace
}  // namespace fdm::pipeline
