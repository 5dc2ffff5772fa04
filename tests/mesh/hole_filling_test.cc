#include "fdm/mesh/hole_filling.h"

#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "fdm/mesh/mesh_generators.h"
#include "test_util.h"

namespace fdm::mesh {
namespace {

using testing::ConsistentlyWound;
using testing::Prepare;
using testing::ZProjectedVolume;

MeshLoadOptions Repair() {
  MeshLoadOptions o;
  o.repair = true;
  return o;
}

// The facets of `mesh` that face up (a normal within 60 degrees of +z).
std::vector<uint32_t> UpwardFacets(const Mesh& mesh) {
  std::vector<uint32_t> up;
  for (uint32_t f = 0; f < mesh.facets.size(); ++f) {
    if (FacetNormal(mesh, f).z > 0.5) up.push_back(f);
  }
  return up;
}

// Repair filled exactly one hole in `p`, and it had `edges` sides.
void ExpectOneFilledHole(const PreparedMesh& p, uint32_t edges) {
  ASSERT_EQ(p.report.holes.filled.size(), 1u);
  EXPECT_EQ(p.report.holes.filled[0].edges, edges);
}

TEST(HoleFilling, ClosesSingleFacetHolesInASphere) {
  Mesh full = MakeSphere({0, 0, 0}, 10, 4000);
  PreparedMesh p = Prepare(MakeSphereWithHoles({0, 0, 0}, 10, 4000, 3), Repair());
  EXPECT_EQ(p.report.holes.filled.size(), 3u);
  EXPECT_TRUE(p.report.holes.left_open.empty());
  EXPECT_EQ(p.report.holes.facets_added, 3u);
  EXPECT_TRUE(p.watertight());
  EXPECT_TRUE(ConsistentlyWound(p));
  EXPECT_NEAR(p.shells.shells[0].volume_mm3, ZProjectedVolume(full), 1e-6);
  for (const HoleRecord& h : p.report.holes.filled) {
    EXPECT_EQ(h.edges, 3u);
    EXPECT_NEAR(Norm(h.centroid), 10.0, 0.2);
  }
}

TEST(HoleFilling, WithoutRepairHolesStayOpen) {
  PreparedMesh p = Prepare(MakeSphereWithHoles({0, 0, 0}, 10, 4000, 3));
  EXPECT_EQ(p.report.open_edges, 9u);
  EXPECT_FALSE(p.watertight());
  EXPECT_FALSE(p.shells.shells[0].closed);
}

TEST(HoleFilling, ClosesAMissingCubeFace) {
  Mesh block = MakeBlock({0, 0, 0}, {2, 3, 4});
  std::vector<uint32_t> top = UpwardFacets(block);
  ASSERT_EQ(top.size(), 2u);
  RemoveFacets(block, top);
  PreparedMesh p = Prepare(block, Repair());
  ASSERT_NO_FATAL_FAILURE(ExpectOneFilledHole(p, 4u));
  EXPECT_EQ(p.report.holes.filled[0].facets_added, 2u);
  EXPECT_TRUE(p.watertight());
  EXPECT_NEAR(p.shells.shells[0].volume_mm3, 24.0, 1e-9);
}

TEST(HoleFilling, ClosesANonConvexHoleByEarClipping) {
  // The Y branch without its front cap: a hole whose outline is the non-convex Y polygon.
  Mesh y = MakeYBranch({0, 0, 0}, 1);
  const double volume = ZProjectedVolume(y);
  double min_y = INFINITY;
  for (const Vec3& v : y.vertices) min_y = std::min(min_y, v.y);
  std::vector<uint32_t> cap;
  for (uint32_t f = 0; f < y.facets.size(); ++f) {
    if (y.corner(f, 0).y == min_y && y.corner(f, 1).y == min_y && y.corner(f, 2).y == min_y) {
      cap.push_back(f);
    }
  }
  ASSERT_GT(cap.size(), 2u);
  RemoveFacets(y, cap);
  PreparedMesh p = Prepare(y, Repair());
  ASSERT_NO_FATAL_FAILURE(ExpectOneFilledHole(p, 9u));
  EXPECT_EQ(p.report.holes.filled[0].facets_added, 7u);
  EXPECT_EQ(p.report.holes.vertices_added, 0u);
  EXPECT_TRUE(p.watertight());
  EXPECT_NEAR(p.shells.shells[0].volume_mm3, volume, 1e-9);
}

TEST(HoleFilling, LeavesALoneSheetOpen) {
  Mesh sheet;
  sheet.vertices = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}};
  sheet.facets = {{0, 1, 2}};
  PreparedMesh p = Prepare(sheet, Repair());
  EXPECT_TRUE(p.report.holes.filled.empty());
  ASSERT_EQ(p.report.holes.left_open.size(), 1u);
  EXPECT_NE(p.report.holes.left_open[0].reason.find("sheet"), std::string::npos);
  EXPECT_EQ(p.mesh.facets.size(), 1u);
}

TEST(HoleFilling, RespectsTheEdgeLimit) {
  Mesh cyl = MakeCylinder({0, 0, 0}, 5, 10, 32);
  RemoveFacets(cyl, UpwardFacets(cyl));
  MeshLoadOptions o = Repair();
  o.holes.max_edges = 16;
  PreparedMesh limited = Prepare(cyl, o);
  ASSERT_EQ(limited.report.holes.left_open.size(), 1u);
  EXPECT_NE(limited.report.holes.left_open[0].reason.find("more than the limit of 16"),
            std::string::npos);
  PreparedMesh filled = Prepare(cyl, Repair());
  ASSERT_NO_FATAL_FAILURE(ExpectOneFilledHole(filled, 32u));
  EXPECT_TRUE(filled.watertight());
}

TEST(HoleFilling, PinchedHolesAreLeftOpen) {
  // Two triangular holes sharing one vertex of a block split into a fan around its top centre.
  Mesh m;
  m.vertices = {{0, 0, 0}, {2, 0, 0}, {2, 2, 0}, {0, 2, 0}, {1, 1, 0}};
  m.facets = {{0, 1, 4}, {2, 3, 4}};  // two triangles touching at vertex 4: a bow-tie sheet
  PreparedMesh p = Prepare(m, Repair());
  EXPECT_TRUE(p.report.holes.filled.empty());
  EXPECT_FALSE(p.report.holes.left_open.empty());
}

}  // namespace
}  // namespace fdm::mesh
