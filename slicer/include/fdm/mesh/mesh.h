// Mesh: an indexed triangle mesh in millimetres. Vertices are unique points; each facet lists
// three vertex indices in counter-clockwise order seen from the side its normal points to.
// A Mesh says nothing about connectivity: MeshTopology (topology.h) adds that.
#pragma once

#include <array>
#include <cstdint>
#include <utility>
#include <vector>

#include "fdm/common/large_vector.h"
#include "fdm/mesh/vec3.h"

namespace fdm::mesh {

using Facet = std::array<uint32_t, 3>;

struct Mesh {
  LargeVector<Vec3> vertices;
  LargeVector<Facet> facets;

  Vec3 corner(uint32_t facet, int k) const { return vertices[facets[facet][k]]; }
};

// Twice the area vector of facet `f`: (b - a) x (c - a). Zero for a degenerate facet.
inline Vec3 FacetAreaVector(const Mesh& mesh, uint32_t f) {
  Vec3 a = mesh.corner(f, 0);
  return Cross(mesh.corner(f, 1) - a, mesh.corner(f, 2) - a);
}

// The unit normal of facet `f` from its winding; zero for a degenerate facet.
inline Vec3 FacetNormal(const Mesh& mesh, uint32_t f) {
  return Normalized(FacetAreaVector(mesh, f));
}

// Reverses the winding of facet `f` (swaps its second and third corners).
inline void FlipFacet(Mesh& mesh, uint32_t f) { std::swap(mesh.facets[f][1], mesh.facets[f][2]); }

// Removes the listed facets (any order, repeats allowed), keeping the others' order and all
// vertices. REQUIRES: every index is a facet of `mesh`.
void RemoveFacets(Mesh& mesh, const std::vector<uint32_t>& facets);

// The bounding box of all vertices.
Box3 Bounds(const Mesh& mesh);

}  // namespace fdm::mesh
