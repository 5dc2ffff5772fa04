#include "fdm/slicer/plane_slicer.h"

#include <cmath>

#include <gtest/gtest.h>

#include "slicer_test_util.h"

namespace fdm::slicer {
namespace {

using testing::Prepare;

TEST(PlaneSlicer, BlockGivesOneCounterClockwiseSquare) {
  mesh::PreparedMesh p = Prepare(mesh::MakeBlock({0, 0, 0}, {10, 20, 5}));
  PlaneSlicer slicer(p);
  std::vector<Contour> cs = slicer.SliceAll(2.5, SectionSide::kFromBelow);
  ASSERT_EQ(cs.size(), 1u);
  EXPECT_TRUE(cs[0].closed);
  EXPECT_TRUE(cs[0].is_outer());
  EXPECT_NEAR(cs[0].area_mm2, 200.0, 1e-9);
  EXPECT_EQ(cs[0].shell, 0u);
  EXPECT_TRUE(IsSimpleRing(cs[0].points));
  EXPECT_NEAR(cs[0].max_abs_nz, 0.0, 1e-12);
  ASSERT_EQ(cs[0].facets.size(), cs[0].points.size());
}

TEST(PlaneSlicer, TopAndBottomFacesExactlyOnThePlane) {
  mesh::PreparedMesh p = Prepare(mesh::MakeBlock({0, 0, 0}, {10, 10, 5}));
  PlaneSlicer slicer(p);
  // The section just below the top face is the block's outline; just above it, nothing.
  std::vector<Contour> below_top = slicer.SliceAll(5.0, SectionSide::kFromBelow);
  ASSERT_EQ(below_top.size(), 1u);
  EXPECT_NEAR(below_top[0].area_mm2, 100.0, 1e-9);
  EXPECT_EQ(below_top[0].points.size(), 4u);
  EXPECT_TRUE(slicer.SliceAll(5.0, SectionSide::kFromAbove).empty());
  std::vector<Contour> above_bottom = slicer.SliceAll(0.0, SectionSide::kFromAbove);
  ASSERT_EQ(above_bottom.size(), 1u);
  EXPECT_NEAR(above_bottom[0].area_mm2, 100.0, 1e-9);
  EXPECT_TRUE(slicer.SliceAll(0.0, SectionSide::kFromBelow).empty());
}

TEST(PlaneSlicer, PlanesThroughVerticesAndEdgesGiveClosedContours) {
  // A sphere's rings of vertices lie exactly on planes z = const; a cone's apex is a vertex.
  mesh::PreparedMesh sphere = Prepare(mesh::MakeSphere({0, 0, 0}, 10, 800));
  PlaneSlicer s(sphere);
  for (const mesh::Vec3& v : sphere.mesh.vertices) {
    if (std::abs(v.z) > 9.9) continue;
    for (SectionSide side : {SectionSide::kFromBelow, SectionSide::kFromAbove}) {
      std::vector<Contour> cs = s.SliceAll(v.z, side);
      ASSERT_EQ(cs.size(), 1u) << v.z;
      EXPECT_TRUE(cs[0].closed);
      EXPECT_TRUE(cs[0].is_outer());
      EXPECT_TRUE(IsSimpleRing(cs[0].points)) << v.z;
    }
  }
  mesh::PreparedMesh tetra = Prepare(mesh::MakeCone({0, 0, 0}, 5, 5, 3));
  PlaneSlicer t(tetra);
  std::vector<Contour> at_base = t.SliceAll(0.0, SectionSide::kFromAbove);
  ASSERT_EQ(at_base.size(), 1u);
  EXPECT_EQ(at_base[0].points.size(), 3u);
  EXPECT_TRUE(t.SliceAll(5.0, SectionSide::kFromAbove).empty());
}

TEST(PlaneSlicer, HollowBoxGivesAnOuterAndAHole) {
  mesh::PreparedMesh p = Prepare(mesh::MakeHollowBox({0, 0, 0}, {10, 10, 10}, 2));
  PlaneSlicer slicer(p);
  std::vector<Contour> cs = slicer.SliceAll(5.0, SectionSide::kFromBelow);
  ASSERT_EQ(cs.size(), 2u);
  const Contour& outer = cs[0].is_outer() ? cs[0] : cs[1];
  const Contour& hole = cs[0].is_outer() ? cs[1] : cs[0];
  EXPECT_NEAR(outer.area_mm2, 100.0, 1e-9);
  EXPECT_NEAR(hole.area_mm2, -36.0, 1e-9);
  EXPECT_NE(outer.shell, hole.shell);
  std::vector<int> parent = NestContours(cs);
  EXPECT_EQ(parent[&hole - cs.data()], &outer - cs.data());
}

TEST(PlaneSlicer, OpenMeshGivesOpenPolylinesNotACrash) {
  mesh::Mesh holed = mesh::MakeSphereWithHoles({0, 0, 0}, 10, 2000, 3);
  mesh::PreparedMesh p = Prepare(holed);
  PlaneSlicer slicer(p);
  size_t open = 0, closed = 0;
  for (double z = -9.95; z < 10; z += 0.05) {
    for (const Contour& c : slicer.SliceAll(z, SectionSide::kFromBelow)) {
      (c.closed ? closed : open)++;
      if (!c.closed) {
        EXPECT_GE(c.points.size(), 2u);
        EXPECT_EQ(c.area_mm2, 0.0);
      }
    }
  }
  EXPECT_GT(open, 0u);
  EXPECT_GT(closed, 0u);
}

TEST(PlaneSlicer, EveryContourOfATorusIsClosedAndSimple) {
  mesh::PreparedMesh p = Prepare(mesh::MakeTorus({0, 0, 0}, 20, 6, 64, 32));
  PlaneSlicer slicer(p);
  for (double z = -5.9; z < 6; z += 0.37) {
    std::vector<Contour> cs = slicer.SliceAll(z, SectionSide::kFromBelow);
    ASSERT_EQ(cs.size(), 2u) << z;  // the outer rim and the hole
    int outers = 0;
    for (const Contour& c : cs) {
      EXPECT_TRUE(c.closed);
      EXPECT_TRUE(IsSimpleRing(c.points));
      outers += c.is_outer();
    }
    EXPECT_EQ(outers, 1);
  }
}

TEST(Geometry2d, SimpleRingDetection) {
  std::vector<Point2> square = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  std::vector<Point2> bow = {{0, 0}, {1, 1}, {1, 0}, {0, 1}};
  EXPECT_TRUE(IsSimpleRing(square));
  EXPECT_FALSE(IsSimpleRing(bow));
  EXPECT_DOUBLE_EQ(SignedArea(square), 1.0);
  EXPECT_DOUBLE_EQ(Perimeter(square), 4.0);
  EXPECT_TRUE(PointInRing({0.5, 0.5}, square));
  EXPECT_FALSE(PointInRing({1.5, 0.5}, square));
}

}  // namespace
}  // namespace fdm::slicer
