// MeshTopology: the connectivity of a Mesh. For every edge, the facet sides that lie on it; for
// every facet side, its edge and the facet across it. Built in O(facets) time by bucketing facet
// sides by their lower vertex; no hashing, no global sort.
//
// Requires fewer than 2^30 facets and 2^31 vertices.
//
// Side k of facet f runs from corner k to corner (k + 1) % 3. An edge with one facet side is open
// (a boundary); with more than two it is non-manifold. Across a non-manifold edge, facets are
// paired by turning around the edge from each facet into the material behind it (using the
// winding as given), so that two solids touching along an edge or face stay separate; a facet
// that finds no partner there has no neighbour on that side.
//
// The topology refers to the mesh by index only: it stays valid while the mesh's facets keep
// their vertex sets. When a facet's winding is reversed with FlipFacet(mesh, f), call
// OnFacetFlipped(f) to keep the two in step.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "fdm/common/large_vector.h"
#include "fdm/mesh/mesh.h"

namespace fdm::mesh {

inline constexpr uint32_t kNoFacet = UINT32_MAX;

// A side of a facet, packed in 32 bits: facet index (up to 2^30 - 1) and side 0, 1 or 2.
class SideRef {
 public:
  constexpr SideRef() = default;
  constexpr SideRef(uint32_t facet, uint32_t side) : bits_(facet << 2 | side) {}
  static constexpr SideRef None() { return SideRef(kNone); }

  constexpr bool valid() const { return bits_ != kNone; }
  constexpr uint32_t facet() const { return bits_ >> 2; }
  constexpr uint32_t side() const { return bits_ & 3u; }
  friend constexpr bool operator==(SideRef, SideRef) = default;

 private:
  static constexpr uint32_t kNone = UINT32_MAX;
  explicit constexpr SideRef(uint32_t bits) : bits_(bits) {}
  uint32_t bits_ = kNone;
};

// An undirected edge between two vertices, v0 < v1.
struct Edge {
  uint32_t v0 = 0;
  uint32_t v1 = 0;
};

class MeshTopology {
 public:
  MeshTopology() = default;

  // Builds the topology of `mesh`. REQUIRES: no facet repeats a vertex (WeldSoup guarantees it).
  static MeshTopology Build(const Mesh& mesh);

  uint32_t edge_count() const { return static_cast<uint32_t>(edges_.size()); }
  uint32_t facet_count() const { return static_cast<uint32_t>(facet_edges_.size()); }
  const Edge& edge(uint32_t e) const { return edges_[e]; }

  // The facet sides lying on edge `e`: one (open), two (manifold) or more (non-manifold).
  std::span<const SideRef> edge_sides(uint32_t e) const {
    return {edge_sides_.data() + edge_offsets_[e], edge_offsets_[e + 1] - edge_offsets_[e]};
  }
  uint32_t edge_facet_count(uint32_t e) const { return edge_offsets_[e + 1] - edge_offsets_[e]; }

  // The edge under side `k` of facet `f`.
  uint32_t facet_edge(uint32_t f, uint32_t k) const { return facet_edges_[f][k]; }

  // The facet side across side `k` of facet `f`, or SideRef::None() when nothing is paired there.
  SideRef neighbor(uint32_t f, uint32_t k) const { return neighbors_[f][k]; }

  // Edges with exactly one facet side, in increasing order.
  const std::vector<uint32_t>& open_edges() const { return open_edges_; }
  // Edges with more than two facet sides, in increasing order.
  const std::vector<uint32_t>& nonmanifold_edges() const { return nonmanifold_edges_; }
  // Facet sides left without a neighbour on a non-manifold edge.
  uint64_t unpaired_sides() const { return unpaired_sides_; }
  // Edges where two facet sides run the same way (inconsistent winding, or duplicate facets).
  const std::vector<uint32_t>& same_direction_edges() const { return same_direction_edges_; }

  // Updates the topology after FlipFacet(mesh, f): sides 0 and 2 of f swap places.
  void OnFacetFlipped(uint32_t f);

 private:
  void PairNonManifold(const Mesh& mesh, uint32_t e);
  void Link(SideRef a, SideRef b);

  LargeVector<Edge> edges_;
  LargeVector<uint32_t> edge_offsets_;  // edge e's sides are edge_sides_[offsets[e], offsets[e+1])
  LargeVector<SideRef> edge_sides_;
  LargeVector<std::array<uint32_t, 3>> facet_edges_;
  LargeVector<std::array<SideRef, 3>> neighbors_;
  std::vector<uint32_t> open_edges_;
  std::vector<uint32_t> nonmanifold_edges_;
  std::vector<uint32_t> same_direction_edges_;
  uint64_t unpaired_sides_ = 0;
};

// Facets that repeat an earlier facet: the same three vertices in the same cyclic order, and
// surplus: each of its edges has an odd number of facet sides, so dropping it leaves the edge
// paired. Returns the later facet of each such pair, in increasing order. A twin wound the other
// way is not a duplicate (two parts sharing a face have such twins), and neither is a copy that
// a second overlapping solid needs to stay closed.
std::vector<uint32_t> FindDuplicateFacets(const Mesh& mesh, const MeshTopology& topology);

}  // namespace fdm::mesh
