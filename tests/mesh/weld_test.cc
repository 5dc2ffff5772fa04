#include "fdm/mesh/weld.h"

#include <gtest/gtest.h>

#include "fdm/mesh/mesh_generators.h"
#include "test_util.h"

namespace fdm::mesh {
namespace {

using testing::SoupOf;

Mesh WeldOk(const TriangleSoup& soup, WeldReport* report, double tol = 0) {
  Result<Mesh> m = WeldSoup(soup, {tol}, report);
  EXPECT_TRUE(m) << m.error().message();
  return m ? *m : Mesh{};
}

TEST(Weld, MergesIdenticalCorners) {
  WeldReport r;
  Mesh m = WeldOk(SoupOf(MakeBlock({0, 0, 0}, {1, 1, 1})), &r);
  EXPECT_EQ(r.corners_in, 36u);
  EXPECT_EQ(r.vertices_out, 8u);
  EXPECT_EQ(m.vertices.size(), 8u);
  EXPECT_EQ(m.facets.size(), 12u);
  EXPECT_EQ(r.degenerate_facets_removed, 0u);
}

TEST(Weld, NegativeZeroIsZero) {
  TriangleSoup soup;
  soup.AddFacet({0, 0, 0}, {1, 0, 0}, {0, 1, 0});
  soup.AddFacet({-0.0, -0.0, 0}, {0, 1, 0}, {0, 0, 1});
  WeldReport r;
  Mesh m = WeldOk(soup, &r);
  EXPECT_EQ(m.vertices.size(), 4u);
}

TEST(Weld, MergesWithinToleranceOnlyWhenAsked) {
  TriangleSoup soup = SoupOf(MakeBlock({0, 0, 0}, {10, 10, 10}));
  soup.corners[0].x += 0.0004;  // a vertex written with round-off
  WeldReport exact, loose;
  EXPECT_EQ(WeldOk(soup, &exact).vertices.size(), 9u);
  EXPECT_EQ(WeldOk(soup, &loose, 0.001).vertices.size(), 8u);
  EXPECT_EQ(loose.vertices_merged_by_tolerance, 1u);
  EXPECT_EQ(loose.vertices_exact, 9u);
}

TEST(Weld, DropsDegenerateFacets) {
  TriangleSoup soup = SoupOf(MakeBlock({0, 0, 0}, {1, 1, 1}));
  soup.AddFacet({0, 0, 0}, {0, 0, 0}, {1, 1, 1});
  soup.AddFacet({0.5, 0, 0}, {0.5 + 1e-6, 0, 0}, {0, 0, 0});  // collapses within tolerance
  WeldReport r;
  Mesh m = WeldOk(soup, &r, 1e-3);
  EXPECT_EQ(r.degenerate_facets_removed, 2u);
  EXPECT_EQ(m.facets.size(), 12u);
  EXPECT_EQ(m.vertices.size(), 8u);  // the vertices only the dropped facets used are gone
}

TEST(Weld, CountsZeroAreaFacetsButKeepsThem) {
  TriangleSoup soup;
  soup.AddFacet({0, 0, 0}, {1, 0, 0}, {2, 0, 0});
  WeldReport r;
  Mesh m = WeldOk(soup, &r);
  EXPECT_EQ(r.zero_area_facets, 1u);
  EXPECT_EQ(m.facets.size(), 1u);
}

TEST(Weld, RefusesImpossibleTolerances) {
  TriangleSoup soup = SoupOf(MakeBlock({0, 0, 0}, {1, 1, 1}));
  Result<Mesh> m = WeldSoup(soup, {-1.0}, nullptr);
  ASSERT_FALSE(m);
  EXPECT_EQ(m.error().code(), StatusCode::kInvalidArgument);
  EXPECT_FALSE(WeldSoup(soup, {NAN}, nullptr));
}

TEST(Weld, IsDeterministicAndGrowsItsTable) {
  // A soup with far more unique points than the table's first guess (half the facet count).
  TriangleSoup soup;
  for (int i = 0; i < 5000; ++i) {
    double x = i * 3.0;
    soup.AddFacet({x, 0, 0}, {x + 1, 0, 0}, {x, 1, 0});
  }
  WeldReport r1, r2;
  Mesh a = WeldOk(soup, &r1), b = WeldOk(soup, &r2);
  EXPECT_EQ(a.vertices.size(), 15000u);
  EXPECT_EQ(a.vertices, b.vertices);
  EXPECT_EQ(a.facets, b.facets);
}

}  // namespace
}  // namespace fdm::mesh
