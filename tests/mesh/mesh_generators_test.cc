#include "fdm/mesh/mesh_generators.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <numbers>
#include <numeric>
#include <set>
#include <tuple>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

namespace fdm::mesh {
namespace {

using Edge = std::pair<uint32_t, uint32_t>;

double SignedVolume(const Mesh& mesh, size_t first = 0, size_t last = SIZE_MAX) {
  last = std::min(last, mesh.facets.size());
  double sum = 0.0;
  for (size_t f = first; f < last; ++f) {
    const Facet& t = mesh.facets[f];
    sum += Dot(mesh.vertices[t[0]], Cross(mesh.vertices[t[1]], mesh.vertices[t[2]]));
  }
  return sum / 6.0;
}

std::map<Edge, int> DirectedEdges(const Mesh& mesh) {
  std::map<Edge, int> count;
  for (const Facet& t : mesh.facets) {
    for (int k = 0; k < 3; ++k) ++count[{t[k], t[(k + 1) % 3]}];
  }
  return count;
}

// Facets per undirected edge.
std::map<Edge, int> UndirectedEdges(const Mesh& mesh) {
  std::map<Edge, int> count;
  for (const Facet& t : mesh.facets) {
    for (int k = 0; k < 3; ++k) {
      ++count[std::minmax(t[k], t[(k + 1) % 3])];
    }
  }
  return count;
}

// The undirected edges not shared by exactly two facets; each of them must be shared by four
// (two solids meeting along it).
std::vector<Edge> FourFacetEdges(const Mesh& mesh) {
  std::vector<Edge> out;
  for (const auto& [e, n] : UndirectedEdges(mesh)) {
    if (n == 2) continue;
    EXPECT_EQ(n, 4);
    out.push_back(e);
  }
  return out;
}

// Every directed edge has its reverse, used by as many facets: consistent winding even where
// the mesh is not manifold.
void ExpectEachDirectedEdgeReversedAsOften(const Mesh& mesh) {
  std::map<Edge, int> directed = DirectedEdges(mesh);
  for (const auto& [e, n] : directed) {
    auto reverse = directed.find({e.second, e.first});
    ASSERT_NE(reverse, directed.end());
    EXPECT_EQ(reverse->second, n);
  }
}

// Connected components of facets joined through shared vertices.
int ShellCount(const Mesh& mesh) {
  std::vector<uint32_t> parent(mesh.vertices.size());
  std::iota(parent.begin(), parent.end(), 0u);
  auto find = [&](uint32_t v) {
    while (parent[v] != v) v = parent[v] = parent[parent[v]];
    return v;
  };
  for (const Facet& t : mesh.facets) {
    parent[find(t[1])] = find(t[0]);
    parent[find(t[2])] = find(t[0]);
  }
  std::set<uint32_t> roots;
  for (const Facet& t : mesh.facets) roots.insert(find(t[0]));
  return static_cast<int>(roots.size());
}

// Welded, indices valid, no degenerate facets, every vertex used.
void ExpectWellFormed(const Mesh& mesh) {
  std::vector<std::tuple<double, double, double>> points;
  for (const Vec3& v : mesh.vertices) points.emplace_back(v.x, v.y, v.z);
  std::sort(points.begin(), points.end());
  EXPECT_EQ(std::adjacent_find(points.begin(), points.end()), points.end()) << "duplicate vertex";
  std::vector<bool> used(mesh.vertices.size(), false);
  for (uint32_t f = 0; f < mesh.facets.size(); ++f) {
    const Facet& t = mesh.facets[f];
    ASSERT_LT(t[0], mesh.vertices.size());
    ASSERT_LT(t[1], mesh.vertices.size());
    ASSERT_LT(t[2], mesh.vertices.size());
    EXPECT_TRUE(t[0] != t[1] && t[1] != t[2] && t[2] != t[0]) << "facet " << f;
    EXPECT_GT(Norm(FacetAreaVector(mesh, f)), 1e-12) << "facet " << f;
    for (uint32_t v : t) used[v] = true;
  }
  EXPECT_EQ(std::count(used.begin(), used.end(), false), 0) << "unused vertex";
}

// Every directed edge occurs once and its reverse once.
void ExpectClosedOrientedManifold(const Mesh& mesh) {
  std::map<Edge, int> edges = DirectedEdges(mesh);
  int bad = 0;
  for (const auto& [e, n] : edges) {
    auto reverse = edges.find({e.second, e.first});
    if (n != 1 || reverse == edges.end() || reverse->second != 1) ++bad;
  }
  EXPECT_EQ(bad, 0);
  EXPECT_EQ(edges.size(), 3 * mesh.facets.size());
}

// Every facet of a convex solid faces away from an interior point.
void ExpectFacingAwayFrom(const Mesh& mesh, Vec3 inside) {
  for (uint32_t f = 0; f < mesh.facets.size(); ++f) {
    Vec3 centroid = (mesh.corner(f, 0) + mesh.corner(f, 1) + mesh.corner(f, 2)) / 3.0;
    EXPECT_GT(Dot(FacetAreaVector(mesh, f), centroid - inside), 0.0) << "facet " << f;
  }
}

// The volume of a polygon (rho, z), counter-clockwise, revolved as a regular `segments`-gon
// prism-wise: segments * sin(2 pi / segments) * (first moment of the polygon about the axis).
double PolygonalRevolutionVolume(const std::vector<std::pair<double, double>>& profile,
                                 uint32_t segments) {
  double moment = 0.0;
  for (size_t i = 0; i < profile.size(); ++i) {
    auto [x0, y0] = profile[i];
    auto [x1, y1] = profile[(i + 1) % profile.size()];
    moment += (x0 + x1) * (x0 * y1 - x1 * y0);
  }
  moment /= 6.0;
  return segments * std::sin(2.0 * std::numbers::pi / segments) * moment;
}

// The number of closed loops in the section of `mesh` by the plane z = `z`, which must miss all
// vertices: crossed edges of one facet are joined, and each loop is one component.
int SectionLoops(const Mesh& mesh, double z) {
  std::map<Edge, uint32_t> crossed;
  std::vector<uint32_t> parent;
  auto find = [&](uint32_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  for (const Facet& t : mesh.facets) {
    std::vector<uint32_t> ids;
    for (int k = 0; k < 3; ++k) {
      Edge e = std::minmax(t[k], t[(k + 1) % 3]);
      if ((mesh.vertices[e.first].z < z) == (mesh.vertices[e.second].z < z)) continue;
      auto [it, inserted] = crossed.try_emplace(e, static_cast<uint32_t>(parent.size()));
      if (inserted) parent.push_back(it->second);
      ids.push_back(it->second);
    }
    if (ids.empty()) continue;
    EXPECT_EQ(ids.size(), 2u);
    if (ids.size() == 2) parent[find(ids[0])] = find(ids[1]);
  }
  int loops = 0;
  for (uint32_t i = 0; i < parent.size(); ++i) loops += find(i) == i;
  return loops;
}

uint32_t RingsOf(uint32_t facets) {
  uint32_t r = 3;
  while (4 * r * (r - 1) < facets) ++r;
  return r;
}

TEST(MeshGenerators, Block) {
  Vec3 min{-1.5, 2.0, 10.0};
  Vec3 max{4.0, 3.25, 12.5};
  Mesh mesh = MakeBlock(min, max);
  EXPECT_EQ(mesh.vertices.size(), 8u);
  EXPECT_EQ(mesh.facets.size(), 12u);
  ExpectWellFormed(mesh);
  ExpectClosedOrientedManifold(mesh);
  EXPECT_EQ(ShellCount(mesh), 1);
  ExpectFacingAwayFrom(mesh, (min + max) / 2.0);
  EXPECT_NEAR(SignedVolume(mesh), 5.5 * 1.25 * 2.5, 1e-12);
  for (const Vec3& v : mesh.vertices) {
    EXPECT_TRUE(v.x == min.x || v.x == max.x);
    EXPECT_TRUE(v.y == min.y || v.y == max.y);
    EXPECT_TRUE(v.z == min.z || v.z == max.z);
  }
}

TEST(MeshGenerators, SphereFacetCountIsNearestAllowed) {
  EXPECT_EQ(SphereFacetCount(0), 24u);
  EXPECT_EQ(SphereFacetCount(24), 24u);
  EXPECT_EQ(SphereFacetCount(1000), 960u);  // r = 16; r = 17 gives 1088
  EXPECT_EQ(SphereFacetCount(1088), 1088u);
  for (uint32_t n : {1u, 30u, 47u, 48u, 49u, 500u, 2000u, 5000u, 12345u}) {
    uint32_t got = SphereFacetCount(n);
    uint32_t best = UINT32_MAX;
    for (uint32_t r = 3; r < 200; ++r) {
      uint32_t c = 4 * r * (r - 1);
      best = std::min(best, c > n ? c - n : n - c);
    }
    EXPECT_EQ(got > n ? got - n : n - got, best) << n;
    uint32_t r = RingsOf(got);
    EXPECT_EQ(4 * r * (r - 1), got) << n;
  }
}

TEST(MeshGenerators, Sphere) {
  Vec3 center{10.0, -20.0, 30.0};
  double radius = 7.5;
  for (uint32_t approx : {0u, 100u, 3000u}) {
    SCOPED_TRACE(approx);
    Mesh mesh = MakeSphere(center, radius, approx);
    uint32_t facets = SphereFacetCount(approx);
    uint32_t r = RingsOf(facets);
    EXPECT_EQ(mesh.facets.size(), facets);
    EXPECT_EQ(mesh.vertices.size(), 2 * r * (r - 1) + 2);
    ExpectWellFormed(mesh);
    ExpectClosedOrientedManifold(mesh);
    EXPECT_EQ(ShellCount(mesh), 1);
    ExpectFacingAwayFrom(mesh, center);
    for (const Vec3& v : mesh.vertices) EXPECT_NEAR(Norm(v - center), radius, 1e-9);
    // Profile: up the meridian from the south pole, then down the axis.
    std::vector<std::pair<double, double>> profile = {{0.0, -radius}};
    for (uint32_t i = r - 1; i >= 1; --i) {
      double theta = std::numbers::pi * i / r;
      profile.emplace_back(radius * std::sin(theta), radius * std::cos(theta));
    }
    profile.emplace_back(0.0, radius);
    double polygonal = PolygonalRevolutionVolume(profile, 2 * r);
    EXPECT_NEAR(SignedVolume(mesh), polygonal, 1e-9 * polygonal);
  }
  Mesh fine = MakeSphere(center, radius, 3000);
  double exact = 4.0 / 3.0 * std::numbers::pi * radius * radius * radius;
  EXPECT_LT(SignedVolume(fine), exact);
  EXPECT_NEAR(SignedVolume(fine), exact, 0.01 * exact);
}

TEST(MeshGenerators, Cylinder) {
  Vec3 base{1.0, 2.0, -3.0};
  double radius = 4.0;
  double height = 9.0;
  for (uint32_t segments : {3u, 7u, 64u, 500u}) {
    SCOPED_TRACE(segments);
    Mesh mesh = MakeCylinder(base, radius, height, segments);
    EXPECT_EQ(mesh.facets.size(), 4 * segments);
    EXPECT_EQ(mesh.vertices.size(), 2 * segments + 2);
    ExpectWellFormed(mesh);
    ExpectClosedOrientedManifold(mesh);
    EXPECT_EQ(ShellCount(mesh), 1);
    ExpectFacingAwayFrom(mesh, base + Vec3{0.0, 0.0, height / 2.0});
    double polygonal =
        segments / 2.0 * std::sin(2.0 * std::numbers::pi / segments) * radius * radius * height;
    EXPECT_NEAR(SignedVolume(mesh), polygonal, 1e-9 * polygonal);
    EXPECT_NEAR(
        PolygonalRevolutionVolume({{0, 0}, {radius, 0}, {radius, height}, {0, height}}, segments),
        polygonal, 1e-9 * polygonal);
  }
  Mesh fine = MakeCylinder(base, radius, height, 500);
  double exact = std::numbers::pi * radius * radius * height;
  EXPECT_NEAR(SignedVolume(fine), exact, 0.001 * exact);
}

TEST(MeshGenerators, Cone) {
  Vec3 base{-5.0, 0.5, 2.0};
  double radius = 6.0;
  double height = 6.0;  // 45 degrees
  for (uint32_t segments : {3u, 16u, 400u}) {
    SCOPED_TRACE(segments);
    Mesh mesh = MakeCone(base, radius, height, segments);
    EXPECT_EQ(mesh.facets.size(), 2 * segments);
    EXPECT_EQ(mesh.vertices.size(), segments + 2);
    ExpectWellFormed(mesh);
    ExpectClosedOrientedManifold(mesh);
    EXPECT_EQ(ShellCount(mesh), 1);
    ExpectFacingAwayFrom(mesh, base + Vec3{0.0, 0.0, height / 4.0});
    double polygonal = segments / 2.0 * std::sin(2.0 * std::numbers::pi / segments) * radius *
                       radius * height / 3.0;
    EXPECT_NEAR(SignedVolume(mesh), polygonal, 1e-9 * polygonal);
    // A side facet rises `height` over the apothem radius * cos(pi / segments), so its normal has
    // n.z / |n.xy| = cos(pi / segments): 45 degrees in the limit.
    for (uint32_t f = 0; f < mesh.facets.size(); ++f) {
      Vec3 n = FacetNormal(mesh, f);
      if (n.z > 0.0) {
        EXPECT_NEAR(n.z, std::cos(std::numbers::pi / segments) * std::hypot(n.x, n.y), 1e-9);
      } else {
        EXPECT_NEAR(n.z, -1.0, 1e-12);
      }
    }
  }
  EXPECT_EQ(MakeCone(base, radius, height, 8).vertices[1], (base + Vec3{0.0, 0.0, height}));
  Mesh fine = MakeCone(base, radius, height, 400);
  double exact = std::numbers::pi * radius * radius * height / 3.0;
  EXPECT_NEAR(SignedVolume(fine), exact, 0.001 * exact);
}

TEST(MeshGenerators, Torus) {
  Vec3 center{3.0, 4.0, 5.0};
  double major = 10.0;
  double minor = 2.5;
  for (auto [n, m] : {std::pair{3u, 3u}, std::pair{12u, 5u}, std::pair{96u, 32u}}) {
    SCOPED_TRACE(testing::Message() << n << "x" << m);
    Mesh mesh = MakeTorus(center, major, minor, n, m);
    EXPECT_EQ(mesh.facets.size(), 2 * n * m);
    EXPECT_EQ(mesh.vertices.size(), n * m);
    ExpectWellFormed(mesh);
    ExpectClosedOrientedManifold(mesh);
    EXPECT_EQ(ShellCount(mesh), 1);
    std::vector<std::pair<double, double>> profile;
    for (uint32_t k = 0; k < m; ++k) {
      double alpha = 2.0 * std::numbers::pi * k / m;
      profile.emplace_back(major + minor * std::cos(alpha), minor * std::sin(alpha));
    }
    double polygonal = PolygonalRevolutionVolume(profile, n);
    EXPECT_NEAR(SignedVolume(mesh), polygonal, 1e-9 * polygonal);
    for (const Vec3& v : mesh.vertices) {
      Vec3 d = v - center;
      double rho = std::hypot(d.x, d.y);
      EXPECT_NEAR(std::hypot(rho - major, d.z), minor, 1e-9);
    }
  }
  Mesh fine = MakeTorus(center, major, minor, 96, 32);
  double exact = 2.0 * std::numbers::pi * major * std::numbers::pi * minor * minor;
  EXPECT_NEAR(SignedVolume(fine), exact, 0.01 * exact);
}

TEST(MeshGenerators, HollowBox) {
  Vec3 min{0.0, 0.0, 0.0};
  Vec3 max{20.0, 10.0, 8.0};
  double wall = 1.5;
  Mesh mesh = MakeHollowBox(min, max, wall);
  EXPECT_EQ(mesh.vertices.size(), 16u);
  EXPECT_EQ(mesh.facets.size(), 24u);
  ExpectWellFormed(mesh);
  ExpectClosedOrientedManifold(mesh);
  EXPECT_EQ(ShellCount(mesh), 2);
  double outer = 20.0 * 10.0 * 8.0;
  double inner = 17.0 * 7.0 * 5.0;
  EXPECT_NEAR(SignedVolume(mesh), outer - inner, 1e-9);
  // The second shell is the void: its facets face into the hollow, so alone it is negative.
  EXPECT_NEAR(SignedVolume(mesh, 0, 12), outer, 1e-9);
  EXPECT_NEAR(SignedVolume(mesh, 12), -inner, 1e-9);
  Vec3 mid = (min + max) / 2.0;
  for (uint32_t f = 12; f < 24; ++f) {
    Vec3 centroid = (mesh.corner(f, 0) + mesh.corner(f, 1) + mesh.corner(f, 2)) / 3.0;
    EXPECT_LT(Dot(FacetAreaVector(mesh, f), centroid - mid), 0.0) << "facet " << f;
  }
}

TEST(MeshGenerators, TouchingBlocks) {
  Vec3 min{1.0, 2.0, 3.0};
  double size = 5.0;
  Mesh mesh = MakeTouchingBlocks(min, size);
  EXPECT_EQ(mesh.vertices.size(), 12u);  // the 4 shared-face corners are shared
  EXPECT_EQ(mesh.facets.size(), 24u);
  ExpectWellFormed(mesh);
  EXPECT_EQ(ShellCount(mesh), 1);
  EXPECT_NEAR(SignedVolume(mesh), 2.0 * size * size * size, 1e-9);
  // The shared face's 4 sides and its one diagonal carry 4 facets each; with different
  // diagonals there would be only 4 such edges.
  std::vector<Edge> non_manifold = FourFacetEdges(mesh);
  for (const Edge& e : non_manifold) {
    EXPECT_EQ(mesh.vertices[e.first].x, min.x + size);
    EXPECT_EQ(mesh.vertices[e.second].x, min.x + size);
  }
  EXPECT_EQ(non_manifold.size(), 5u);
  ExpectEachDirectedEdgeReversedAsOften(mesh);
}

TEST(MeshGenerators, YBranch) {
  Vec3 origin{5.0, -2.0, 1.0};
  double scale = 2.5;
  Mesh mesh = MakeYBranch(origin, scale);
  EXPECT_EQ(mesh.vertices.size(), 18u);
  EXPECT_EQ(mesh.facets.size(), 32u);
  ExpectWellFormed(mesh);
  ExpectClosedOrientedManifold(mesh);
  EXPECT_EQ(ShellCount(mesh), 1);
  const std::vector<std::pair<double, double>> polygon = {{-1, 0}, {1, 0},  {1, 2},  {3, 5}, {1, 5},
                                                          {0, 3},  {-1, 5}, {-3, 5}, {-1, 2}};
  double twice_area = 0.0;
  for (size_t i = 0; i < polygon.size(); ++i) {
    auto [x0, z0] = polygon[i];
    auto [x1, z1] = polygon[(i + 1) % polygon.size()];
    twice_area += x0 * z1 - x1 * z0;
  }
  double area = std::abs(twice_area) / 2.0 * scale * scale;
  double depth = 2.0 * scale;
  EXPECT_NEAR(SignedVolume(mesh), area * depth, 1e-9);
  // Each cap's triangles all face outwards and their areas add up to the polygon: no overlap.
  double front = 0.0;
  double back = 0.0;
  for (uint32_t f = 0; f < mesh.facets.size(); ++f) {
    Vec3 a = FacetAreaVector(mesh, f);
    if (a.x != 0.0 || a.z != 0.0) {
      EXPECT_NEAR(a.y, 0.0, 1e-12);
      continue;
    }
    double y = mesh.corner(f, 0).y;
    if (y < origin.y) {
      EXPECT_LT(a.y, 0.0);
      front += Norm(a) / 2.0;
    } else {
      EXPECT_GT(a.y, 0.0);
      back += Norm(a) / 2.0;
    }
  }
  EXPECT_NEAR(front, area, 1e-9);
  EXPECT_NEAR(back, area, 1e-9);
  // Horizontal cross-sections: one loop near the bottom, two near the top.
  EXPECT_EQ(SectionLoops(mesh, origin.z + 1.0 * scale), 1);
  EXPECT_EQ(SectionLoops(mesh, origin.z + 4.0 * scale), 2);
  for (const Vec3& v : mesh.vertices) {
    EXPECT_TRUE(v.y == origin.y - scale || v.y == origin.y + scale);
  }
}

TEST(MeshGenerators, BowTie) {
  Vec3 min{-2.0, -3.0, 0.5};
  double size = 4.0;
  Mesh mesh = MakeBowTie(min, size);
  EXPECT_EQ(mesh.vertices.size(), 14u);
  EXPECT_EQ(mesh.facets.size(), 24u);
  ExpectWellFormed(mesh);
  EXPECT_EQ(ShellCount(mesh), 1);
  EXPECT_NEAR(SignedVolume(mesh), 2.0 * size * size * size, 1e-9);
  std::vector<Edge> non_manifold = FourFacetEdges(mesh);
  for (const Edge& e : non_manifold) {
    Vec3 a = mesh.vertices[e.first];
    Vec3 b = mesh.vertices[e.second];
    EXPECT_EQ(a.x, min.x + size);
    EXPECT_EQ(a.y, min.y + size);
    EXPECT_EQ(b.x, min.x + size);
    EXPECT_EQ(b.y, min.y + size);
    EXPECT_EQ(std::abs(a.z - b.z), size);
  }
  EXPECT_EQ(non_manifold.size(), 1u);
  ExpectEachDirectedEdgeReversedAsOften(mesh);
}

TEST(MeshGenerators, RemoveFacets) {
  Mesh mesh = MakeBlock({0, 0, 0}, {1, 1, 1});
  Mesh original = mesh;
  RemoveFacets(mesh, {7, 2, 7, 11});
  EXPECT_EQ(mesh.vertices.size(), 8u);
  ASSERT_EQ(mesh.facets.size(), 9u);
  std::vector<uint32_t> kept = {0, 1, 3, 4, 5, 6, 8, 9, 10};
  for (size_t i = 0; i < kept.size(); ++i) EXPECT_EQ(mesh.facets[i], original.facets[kept[i]]);
  RemoveFacets(mesh, {});
  EXPECT_EQ(mesh.facets.size(), 9u);
}

TEST(MeshGenerators, SphereWithHoles) {
  Vec3 center{0.0, 0.0, 25.0};
  // 2000 asks for r = 23: 11 usable bands of 23 vertex-disjoint facets give at most 253 holes.
  for (auto [approx, holes] :
       {std::pair{24u, 1u}, std::pair{24u, 3u}, std::pair{2000u, 1u}, std::pair{2000u, 7u},
        std::pair{2000u, 40u}, std::pair{2000u, 253u}}) {
    SCOPED_TRACE(testing::Message() << approx << " facets, " << holes << " holes");
    Mesh mesh = MakeSphereWithHoles(center, 10.0, approx, holes);
    uint32_t facets = SphereFacetCount(approx);
    uint32_t r = RingsOf(facets);
    EXPECT_EQ(mesh.facets.size(), facets - holes);
    EXPECT_EQ(mesh.vertices.size(), 2 * r * (r - 1) + 2);
    ExpectWellFormed(mesh);
    std::map<Edge, int> directed = DirectedEdges(mesh);
    int open = 0;
    std::set<uint32_t> rim;
    for (const auto& [e, n] : directed) {
      EXPECT_EQ(n, 1);
      if (!directed.contains({e.second, e.first})) {
        ++open;
        rim.insert(e.first);
        rim.insert(e.second);
        // Not in a pole fan: both ends are ring vertices.
        EXPECT_NE(e.first, 0u);
        EXPECT_NE(e.second, 0u);
        EXPECT_NE(e.first, mesh.vertices.size() - 1);
        EXPECT_NE(e.second, mesh.vertices.size() - 1);
      }
    }
    EXPECT_EQ(open, static_cast<int>(3 * holes));
    EXPECT_EQ(rim.size(), 3 * holes);  // the holes share no vertex
  }
  EXPECT_EQ(MakeSphereWithHoles(center, 10.0, 500, 0).facets.size(), SphereFacetCount(500));
}

TEST(MeshGenerators, TranslateAndAppend) {
  Mesh a = MakeBlock({0, 0, 0}, {1, 2, 3});
  Mesh b = MakeCone({0, 0, 0}, 1.0, 2.0, 6);
  Translate(b, {10.0, 0.0, 0.0});
  EXPECT_EQ(b.vertices[1], (Vec3{10.0, 0.0, 2.0}));
  Mesh both = a;
  AppendMesh(both, b);
  EXPECT_EQ(both.vertices.size(), a.vertices.size() + b.vertices.size());
  ASSERT_EQ(both.facets.size(), a.facets.size() + b.facets.size());
  uint32_t offset = static_cast<uint32_t>(a.vertices.size());
  for (size_t f = 0; f < b.facets.size(); ++f) {
    const Facet& t = both.facets[a.facets.size() + f];
    EXPECT_EQ(t,
              (Facet{b.facets[f][0] + offset, b.facets[f][1] + offset, b.facets[f][2] + offset}));
  }
  ExpectClosedOrientedManifold(both);
  EXPECT_EQ(ShellCount(both), 2);
  EXPECT_NEAR(SignedVolume(both), SignedVolume(a) + SignedVolume(b), 1e-9);
}

}  // namespace
}  // namespace fdm::mesh
