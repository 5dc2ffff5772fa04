#include "fdm/mesh/shells.h"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "fdm/mesh/mesh_generators.h"
#include "test_util.h"

namespace fdm::mesh {
namespace {

using testing::ConsistentlyWound;
using testing::Prepare;
using testing::ZProjectedVolume;

TEST(Shells, HollowBoxHasAnInwardFacingVoid) {
  PreparedMesh p = Prepare(MakeHollowBox({0, 0, 0}, {10, 10, 10}, 2));
  ASSERT_EQ(p.shells.shells.size(), 2u);
  const Shell& outer = p.shells.shells[0];
  const Shell& inner = p.shells.shells[1];
  EXPECT_TRUE(outer.closed && inner.closed);
  EXPECT_FALSE(outer.is_void());
  EXPECT_TRUE(inner.is_void());
  EXPECT_EQ(inner.depth, 1u);
  EXPECT_EQ(inner.parent, 0u);
  EXPECT_NEAR(outer.volume_mm3, 1000.0, 1e-9);
  EXPECT_NEAR(inner.volume_mm3, -216.0, 1e-9);
  EXPECT_NEAR(ZProjectedVolume(p.mesh), 784.0, 1e-9);
  EXPECT_EQ(p.report.shells_reversed, 0u);
}

TEST(Shells, VoidWrittenOutwardIsTurnedInward) {
  Mesh outer = MakeBlock({0, 0, 0}, {10, 10, 10});
  AppendMesh(outer, MakeBlock({2, 2, 2}, {8, 8, 8}));  // wrongly facing outward
  PreparedMesh p = Prepare(outer);
  ASSERT_EQ(p.shells.shells.size(), 2u);
  EXPECT_TRUE(p.shells.shells[1].reversed);
  EXPECT_NEAR(p.shells.shells[1].volume_mm3, -216.0, 1e-9);
  EXPECT_EQ(p.report.shells_reversed, 1u);
}

TEST(Shells, PartInsideAVoidFacesOutward) {
  Mesh m = MakeHollowBox({0, 0, 0}, {10, 10, 10}, 2);
  Mesh core = MakeBlock({4, 4, 4}, {6, 6, 6});
  for (uint32_t f = 0; f < core.facets.size(); ++f) FlipFacet(core, f);  // written inward
  AppendMesh(m, core);
  PreparedMesh p = Prepare(m);
  ASSERT_EQ(p.shells.shells.size(), 3u);
  EXPECT_EQ(p.shells.shells[2].depth, 2u);
  EXPECT_EQ(p.shells.shells[2].parent, 1u);
  EXPECT_NEAR(p.shells.shells[2].volume_mm3, 8.0, 1e-9);
  EXPECT_TRUE(p.shells.shells[2].reversed);
}

TEST(Shells, InsideOutSphereIsReversed) {
  Mesh sphere = MakeSphere({0, 0, 0}, 10, 4000);
  for (uint32_t f = 0; f < sphere.facets.size(); ++f) FlipFacet(sphere, f);
  PreparedMesh p = Prepare(sphere);
  ASSERT_EQ(p.shells.shells.size(), 1u);
  EXPECT_TRUE(p.shells.shells[0].reversed);
  EXPECT_GT(p.shells.shells[0].volume_mm3, 0.0);
  EXPECT_EQ(p.report.facets_flipped, 0u);
}

TEST(Shells, FacetsAgainstTheirNeighboursAreFlipped) {
  Mesh sphere = MakeSphere({0, 0, 0}, 10, 4000);
  const double volume = ZProjectedVolume(sphere);
  for (uint32_t f = 0; f < sphere.facets.size(); f += 7) FlipFacet(sphere, f);
  PreparedMesh p = Prepare(sphere);
  ASSERT_EQ(p.shells.shells.size(), 1u);
  EXPECT_EQ(p.report.facets_flipped, (sphere.facets.size() + 6) / 7);
  EXPECT_TRUE(ConsistentlyWound(p));
  EXPECT_NEAR(p.shells.shells[0].volume_mm3, volume, 1e-9 * volume);
}

TEST(Shells, VolumesAndAreasOfGeneratedSolids) {
  PreparedMesh torus = Prepare(MakeTorus({0, 0, 5}, 20, 5, 256, 128));
  const double pi = std::numbers::pi;
  EXPECT_NEAR(torus.shells.shells[0].volume_mm3, 2 * pi * pi * 20 * 25, 0.002 * 2 * pi * pi * 500);
  EXPECT_NEAR(torus.shells.shells[0].area_mm2, 4 * pi * pi * 20 * 5, 0.002 * 4 * pi * pi * 100);
  PreparedMesh sphere = Prepare(MakeSphere({1, 2, 3}, 10, 100000));
  EXPECT_NEAR(sphere.shells.shells[0].volume_mm3, 4.0 / 3 * pi * 1000, 0.001 * 4.0 / 3 * pi * 1000);
  EXPECT_NEAR(sphere.shells.shells[0].volume_mm3, ZProjectedVolume(sphere.mesh), 1e-6);
  EXPECT_NEAR(sphere.shells.shells[0].bounds.max.z, 13.0, 1e-9);
}

TEST(Shells, YBranchIsOneClosedShell) {
  PreparedMesh p = Prepare(MakeYBranch({0, 0, 0}, 2));
  ASSERT_EQ(p.shells.shells.size(), 1u);
  EXPECT_TRUE(p.watertight());
  EXPECT_GT(p.shells.shells[0].volume_mm3, 0.0);
}

TEST(Shells, MoebiusStripIsNotOrientable) {
  Mesh m;
  const int n = 24;
  for (int i = 0; i < n; ++i) {
    double t = 2 * std::numbers::pi * i / n;
    for (int side : {-1, 1}) {
      double w = side * std::cos(t / 2), h = side * std::sin(t / 2);
      m.vertices.push_back({(10 + w * 2) * std::cos(t), (10 + w * 2) * std::sin(t), h * 2});
    }
  }
  for (uint32_t i = 0; i < n; ++i) {
    uint32_t a = 2 * i, b = 2 * i + 1;
    uint32_t c = i + 1 < n ? 2 * (i + 1) : 1, d = i + 1 < n ? 2 * (i + 1) + 1 : 0;  // the twist
    m.facets.push_back({a, c, b});
    m.facets.push_back({b, c, d});
  }
  PreparedMesh p = Prepare(m);
  ASSERT_EQ(p.shells.shells.size(), 1u);
  EXPECT_FALSE(p.shells.shells[0].orientable);
  EXPECT_FALSE(p.watertight());
  bool warned = false;
  for (const std::string& w : p.report.warnings) warned |= w.find("not orientable") != w.npos;
  EXPECT_TRUE(warned);
}

TEST(Shells, WindingNumberInsideOutsideAndOnTheSurface) {
  PreparedMesh p = Prepare(MakeSphere({0, 0, 0}, 10, 2000));
  EXPECT_NEAR(WindingNumber(p.mesh, p.shells, 0, {0, 0, 0}), 1.0, 1e-9);
  EXPECT_NEAR(WindingNumber(p.mesh, p.shells, 0, {3, 4, 5}), 1.0, 1e-9);
  EXPECT_NEAR(WindingNumber(p.mesh, p.shells, 0, {30, 0, 0}), 0.0, 1e-9);
}

TEST(Shells, SideBySidePartsAreNotNested) {
  Mesh m = MakeSphere({0, 0, 10}, 10, 2000);
  AppendMesh(m, MakeBlock({15, -5, 0}, {25, 5, 10}));
  PreparedMesh p = Prepare(m);
  ASSERT_EQ(p.shells.shells.size(), 2u);
  for (const Shell& s : p.shells.shells) {
    EXPECT_EQ(s.depth, 0u);
    EXPECT_GT(s.volume_mm3, 0.0);
  }
  // Every facet of the block carries the block's shell id.
  for (uint32_t f = 0; f < p.mesh.facets.size(); ++f) {
    bool in_block = p.mesh.corner(f, 0).x >= 15;
    EXPECT_EQ(p.shells.facet_shell[f], in_block ? 1u : 0u);
  }
}

}  // namespace
}  // namespace fdm::mesh
