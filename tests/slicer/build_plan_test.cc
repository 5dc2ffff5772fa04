#include "fdm/slicer/build_plan.h"

#include <cmath>
#include <set>

#include <gtest/gtest.h>

#include "slicer_test_util.h"

namespace fdm::slicer {
namespace {

using testing::Decompose;
using testing::kIn;
using testing::Plan;
using testing::Prepare;
using testing::ValueOrFail;

// A sphere and a block side by side, as the thesis' build 3 (parts A and B together).
struct SphereAndBlock {
  SphereAndBlock() {
    std::vector<PartPlacement> parts;
    parts.push_back({"sphere", Prepare(mesh::MakeSphere({0, 0, 0}, 0.5 * kIn, 20000)), {}});
    parts.push_back({"block", Prepare(mesh::MakeBlock({0, 0, 0}, {kIn, kIn, kIn})), {}});
    build = ValueOrFail(LayOutBuild(std::move(parts)), "laying out the build");
    slabs = Decompose(build.mesh, {}, build.shell_part);
  }
  Build build;
  SlabDecomposition slabs;
};

TEST(BuildPlan, LocalGivesTheSphereAndTheBlockDifferentThicknesses) {
  SphereAndBlock b;
  BuildPlan local = Plan(b.build.mesh, b.slabs, SlicingMethod::kLocal, b.build.shell_part);
  BuildPlan conv = Plan(b.build.mesh, b.slabs, SlicingMethod::kConventional, b.build.shell_part);
  int differ = 0;
  for (size_t i = 0; i < local.regions.size(); ++i) {
    const Region& r = local.regions[i];
    const Region& c = conv.regions[i];
    ASSERT_EQ(r.slab, c.slab);
    if (r.part == 1) {
      EXPECT_EQ(r.alpha, 2);  // the block keeps 0.015 in under local slicing
      // Under conventional slicing it takes the sphere's thickness in that slab.
      int sphere_alpha = 0;
      for (const Region& o : conv.regions) {
        if (o.slab == c.slab && o.part == 0) sphere_alpha = o.alpha;
      }
      if (sphere_alpha != 0) {
        EXPECT_EQ(c.alpha, sphere_alpha);
      }
      differ += c.alpha != r.alpha;
    }
  }
  EXPECT_GT(differ, 10);
  EXPECT_LT(local.summary.area_passes_mm2, conv.summary.area_passes_mm2);
  EXPECT_LT(local.summary.layers, conv.summary.layers);
}

TEST(BuildPlan, MethodsOrderAsTheThesisFound) {
  SphereAndBlock b;
  BuildPlan u = Plan(b.build.mesh, b.slabs, SlicingMethod::kUniform, b.build.shell_part);
  BuildPlan c = Plan(b.build.mesh, b.slabs, SlicingMethod::kConventional, b.build.shell_part);
  BuildPlan l = Plan(b.build.mesh, b.slabs, SlicingMethod::kLocal, b.build.shell_part);
  EXPECT_GT(u.summary.area_passes_mm2, c.summary.area_passes_mm2);
  EXPECT_GT(c.summary.area_passes_mm2, l.summary.area_passes_mm2);
  EXPECT_GE(u.summary.machine_steps, c.summary.machine_steps);
  for (const Region& r : u.regions) {
    for (const Layer& layer : r.layers) EXPECT_NEAR(layer.thickness_mm, 0.005 * kIn, 1e-9);
  }
}

TEST(BuildPlan, MachineStepsAreTheUnionOfLayerTops) {
  SphereAndBlock b;
  BuildPlan plan = Plan(b.build.mesh, b.slabs, SlicingMethod::kLocal, b.build.shell_part);
  std::set<int64_t> tops;
  uint64_t deposits = 0;
  for (const Region& r : plan.regions) {
    double bottom = r.z_lo_mm;  // each layer of a region's stack lies on the one below it
    int index = 0;
    for (const Layer& l : r.layers) {
      tops.insert(l.tick);
      for (; index + 1 < l.index; ++index) bottom += r.thickness_mm;  // a layer with no material
      EXPECT_NEAR(l.z_top_mm - l.thickness_mm, bottom, 1e-9);
      EXPECT_LE(l.z_top_mm, r.z_hi_mm + 1e-9);
      bottom = l.z_top_mm;
      index = l.index;
    }
    deposits += r.layers.size();
  }
  ASSERT_EQ(plan.steps.size(), tops.size());
  uint64_t listed = 0;
  for (size_t i = 0; i < plan.steps.size(); ++i) {
    if (i > 0) {
      EXPECT_GT(plan.steps[i].tick, plan.steps[i - 1].tick);
    }
    for (const LayerRef& ref : plan.steps[i].layers) {
      EXPECT_EQ(plan.regions[ref.region].layers[ref.layer].tick, plan.steps[i].tick);
    }
    listed += plan.steps[i].layers.size();
  }
  EXPECT_EQ(listed, deposits);
  EXPECT_EQ(plan.summary.layers, deposits);
}

TEST(BuildPlan, PredictedCuspStaysWithinToleranceWhereReachable) {
  // Where |n_z| <= C_max / L_min some calibrated layer meets C_max; local slicing must use it.
  mesh::Mesh m = mesh::MakeSphere({0, 0, 0}, 0.6 * kIn, 40000);
  mesh::AppendMesh(m, mesh::MakeTorus({2 * kIn, 0, 0}, 0.5 * kIn, 0.2 * kIn, 96, 48));
  mesh::AppendMesh(m, mesh::MakeCone({0, 2 * kIn, -0.6 * kIn}, 0.5 * kIn, 0.9 * kIn, 64));
  mesh::PreparedMesh p = Prepare(m);
  SlabDecomposition d = Decompose(p);
  BuildPlan plan = Plan(p, d, SlicingMethod::kLocal);
  const double c_max = d.params.c_max.mm();
  const double reachable = d.params.c_max / d.params.l_min;
  for (const Region& r : plan.regions) {
    const SubSlab& sub = d.slabs[r.slab].sub_slabs[r.sub_slab];
    for (uint32_t f : sub.facets) {
      const double nz = std::abs(mesh::FacetNormal(p.mesh, f).z);
      if (nz <= reachable) {
        EXPECT_LE(r.thickness_mm * nz, c_max + 1e-12) << f;
      }
    }
  }
  EXPECT_LE(plan.summary.worst_cusp_reachable_mm, c_max + 1e-12);
  EXPECT_GT(plan.summary.worst_cusp_mm, c_max);  // near-flat surfaces at L_min exceed it
}

TEST(BuildPlan, EveryLayerContourIsClosedAndSimple) {
  SphereAndBlock b;
  BuildPlan plan = Plan(b.build.mesh, b.slabs, SlicingMethod::kLocal, b.build.shell_part);
  size_t contours = 0;
  for (const Region& r : plan.regions) {
    for (const Layer& l : r.layers) {
      EXPECT_GT(l.area_mm2, 0.0);
      for (const Contour& c : l.contours) {
        EXPECT_TRUE(c.closed);
        EXPECT_TRUE(IsSimpleRing(c.points));
        ++contours;
      }
    }
  }
  EXPECT_GT(contours, 100u);
}

TEST(BuildPlan, RegionsRecordTheTestsThatFormedThem) {
  SphereAndBlock b;
  BuildPlan plan = Plan(b.build.mesh, b.slabs, SlicingMethod::kLocal, b.build.shell_part);
  bool block_direct = false, sphere_indirect = false;
  for (const Region& r : plan.regions) {
    if (r.kind != SubSlabKind::kThrough) continue;
    ASSERT_FALSE(r.formed_by.empty());
    // The block's wall facets span whole slabs; the sphere's facets are shorter than a slab, so
    // its contours are joined by a path over the surface instead.
    if (r.part == 1) block_direct |= r.formed_by[0] == MatchTest::kDirect;
    if (r.part == 0) sphere_indirect |= r.formed_by[0] == MatchTest::kIndirect;
  }
  EXPECT_TRUE(block_direct);
  EXPECT_TRUE(sphere_indirect);
}

}  // namespace
}  // namespace fdm::slicer
