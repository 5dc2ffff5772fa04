#include "fdm/mesh/topology.h"

#include <gtest/gtest.h>

#include "fdm/mesh/mesh_generators.h"
#include "test_util.h"

namespace fdm::mesh {
namespace {

using testing::Prepare;

// Every paired side's neighbour points back at it, across the same edge.
void ExpectSymmetric(const MeshTopology& t) {
  for (uint32_t f = 0; f < t.facet_count(); ++f) {
    for (uint32_t k = 0; k < 3; ++k) {
      SideRef n = t.neighbor(f, k);
      if (!n.valid()) continue;
      EXPECT_EQ(t.neighbor(n.facet(), n.side()), SideRef(f, k));
      EXPECT_EQ(t.facet_edge(f, k), t.facet_edge(n.facet(), n.side()));
    }
  }
}

TEST(Topology, BlockHasEighteenManifoldEdges) {
  Mesh block = MakeBlock({0, 0, 0}, {1, 1, 1});
  MeshTopology t = MeshTopology::Build(block);
  EXPECT_EQ(t.edge_count(), 18u);
  EXPECT_TRUE(t.open_edges().empty());
  EXPECT_TRUE(t.nonmanifold_edges().empty());
  for (uint32_t e = 0; e < t.edge_count(); ++e) {
    EXPECT_EQ(t.edge_facet_count(e), 2u);
    EXPECT_LT(t.edge(e).v0, t.edge(e).v1);
    for (SideRef s : t.edge_sides(e)) {
      const Facet& f = block.facets[s.facet()];
      uint32_t a = f[s.side()], b = f[(s.side() + 1) % 3];
      EXPECT_EQ(std::min(a, b), t.edge(e).v0);
      EXPECT_EQ(std::max(a, b), t.edge(e).v1);
      EXPECT_EQ(t.facet_edge(s.facet(), s.side()), e);
    }
  }
  ExpectSymmetric(t);
}

TEST(Topology, SphereSatisfiesEuler) {
  Mesh sphere = MakeSphere({0, 0, 0}, 10, 20000);
  MeshTopology t = MeshTopology::Build(sphere);
  int64_t v = static_cast<int64_t>(sphere.vertices.size());
  int64_t e = t.edge_count();
  int64_t f = static_cast<int64_t>(sphere.facets.size());
  EXPECT_EQ(v - e + f, 2);
  EXPECT_EQ(2 * e, 3 * f);
  ExpectSymmetric(t);
}

TEST(Topology, TorusHasGenusOne) {
  Mesh torus = MakeTorus({0, 0, 0}, 10, 3, 32, 16);
  MeshTopology t = MeshTopology::Build(torus);
  EXPECT_EQ(static_cast<int64_t>(torus.vertices.size()) - t.edge_count() +
                static_cast<int64_t>(torus.facets.size()),
            0);
}

TEST(Topology, HolesAreOpenEdges) {
  Mesh holed = MakeSphereWithHoles({0, 0, 0}, 10, 2000, 4);
  MeshTopology t = MeshTopology::Build(holed);
  EXPECT_EQ(t.open_edges().size(), 12u);
  for (uint32_t e : t.open_edges()) EXPECT_EQ(t.edge_facet_count(e), 1u);
  ExpectSymmetric(t);
}

TEST(Topology, BowTieEdgeIsNonManifoldAndPairedWithinEachBlock) {
  PreparedMesh p = Prepare(MakeBowTie({0, 0, 0}, 10));
  ASSERT_EQ(p.topology.nonmanifold_edges().size(), 1u);
  uint32_t e = p.topology.nonmanifold_edges()[0];
  EXPECT_EQ(p.topology.edge_facet_count(e), 4u);
  EXPECT_EQ(p.topology.unpaired_sides(), 0u);
  // Each side on the shared edge is paired with a facet of its own block.
  for (SideRef s : p.topology.edge_sides(e)) {
    SideRef n = p.topology.neighbor(s.facet(), s.side());
    ASSERT_TRUE(n.valid());
    EXPECT_EQ(p.shells.facet_shell[s.facet()], p.shells.facet_shell[n.facet()]);
  }
  ASSERT_EQ(p.shells.shells.size(), 2u);
  for (const Shell& s : p.shells.shells) {
    EXPECT_TRUE(s.closed);
    EXPECT_EQ(s.facet_count, 12u);
    EXPECT_NEAR(s.volume_mm3, 1000.0, 1e-9);
  }
  ExpectSymmetric(p.topology);
}

TEST(Topology, TouchingBlocksStaySeparateShells) {
  PreparedMesh p = Prepare(MakeTouchingBlocks({0, 0, 0}, 10));
  EXPECT_GT(p.topology.nonmanifold_edges().size(), 0u);
  EXPECT_EQ(p.topology.unpaired_sides(), 0u);
  ASSERT_EQ(p.shells.shells.size(), 2u);
  for (const Shell& s : p.shells.shells) {
    EXPECT_TRUE(s.closed);
    EXPECT_EQ(s.facet_count, 12u);
    EXPECT_EQ(s.depth, 0u);
    EXPECT_NEAR(s.volume_mm3, 1000.0, 1e-9);
  }
  EXPECT_NE(p.shells.shells[0].bounds.min.x, p.shells.shells[1].bounds.min.x);
  EXPECT_TRUE(p.watertight());  // touching is not a hole
}

TEST(Topology, FlippingKeepsTopologyInStepWithARebuild) {
  Mesh m = MakeTorus({0, 0, 0}, 10, 3, 16, 8);
  MeshTopology t = MeshTopology::Build(m);
  for (uint32_t f : {0u, 5u, 77u, 200u}) {
    FlipFacet(m, f);
    t.OnFacetFlipped(f);
  }
  MeshTopology rebuilt = MeshTopology::Build(m);
  ASSERT_EQ(t.edge_count(), rebuilt.edge_count());
  for (uint32_t f = 0; f < m.facets.size(); ++f) {
    for (uint32_t k = 0; k < 3; ++k) {
      EXPECT_EQ(t.neighbor(f, k), rebuilt.neighbor(f, k)) << f << " " << k;
      EXPECT_EQ(t.facet_edge(f, k), rebuilt.facet_edge(f, k));
    }
  }
}

TEST(Topology, FindsDuplicateFacetsButNotOppositeTwins) {
  Mesh m = MakeBlock({0, 0, 0}, {1, 1, 1});
  const Facet f0 = m.facets[0];
  // A facet of the opposite face: it shares no vertex with facet 0.
  Facet far{};
  for (const Facet& f : m.facets) {
    bool shares = false;
    for (uint32_t v : f) shares |= v == f0[0] || v == f0[1] || v == f0[2];
    if (!shares) far = f;
  }
  m.facets.push_back({f0[1], f0[2], f0[0]});     // facet 0 again, rotated: a duplicate
  m.facets.push_back({far[0], far[2], far[1]});  // reversed: a twin, as where parts touch
  MeshTopology t = MeshTopology::Build(m);
  EXPECT_EQ(FindDuplicateFacets(m, t), std::vector<uint32_t>{12});
  PreparedMesh p = Prepare(m);
  EXPECT_EQ(p.report.duplicate_facets_removed, 1u);
  EXPECT_EQ(p.mesh.facets.size(), 13u);
}

TEST(Topology, KeepsACopyThatASecondSolidNeeds) {
  // Two blocks of different depth sharing their front face: both copies of it are needed.
  Mesh m = MakeBlock({0, 0, 0}, {10, 10, 10});
  AppendMesh(m, MakeBlock({0, 0, 0}, {10, 5, 10}));
  PreparedMesh p = Prepare(m);
  EXPECT_EQ(p.report.duplicate_facets_removed, 0u);
}

TEST(Topology, InconsistentWindingShowsAsSameDirectionEdges) {
  Mesh m = MakeBlock({0, 0, 0}, {1, 1, 1});
  FlipFacet(m, 3);
  MeshTopology t = MeshTopology::Build(m);
  EXPECT_EQ(t.same_direction_edges().size(), 3u);
  EXPECT_TRUE(FindDuplicateFacets(m, t).empty());
}

TEST(Topology, CoincidentCopiesOfASolidPairWithinEachCopy) {
  Mesh m = MakeTorus({0, 0, 0}, 10, 3, 24, 12);
  const Mesh one = m;
  AppendMesh(m, one);
  AppendMesh(m, one);
  PreparedMesh p = Prepare(m);
  EXPECT_EQ(p.topology.unpaired_sides(), 0u);
  ASSERT_EQ(p.shells.shells.size(), 3u);
  for (const Shell& s : p.shells.shells) {
    EXPECT_TRUE(s.closed);
    EXPECT_EQ(s.facet_count, one.facets.size());
  }
}

TEST(Topology, EmptyMesh) {
  MeshTopology t = MeshTopology::Build(Mesh{});
  EXPECT_EQ(t.edge_count(), 0u);
  EXPECT_EQ(t.facet_count(), 0u);
}

}  // namespace
}  // namespace fdm::mesh
