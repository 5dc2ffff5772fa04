// Procedural test meshes, in millimetres. Every generated mesh is welded (each point appears once
// as a vertex and facets index the shared vertices), has no degenerate facets, and has every
// facet wound counter-clockwise seen from outside the material: normals point away from the
// material, so the inner shell of a hollow box faces into the hollow. Closed meshes are closed
// 2-manifolds per shell, except where a name says otherwise (touching blocks, bow tie). Invalid
// arguments (non-positive sizes, too few segments) are bugs and assert.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "fdm/mesh/mesh.h"
#include "fdm/mesh/vec3.h"

namespace fdm::mesh {

// An axis-aligned box from `min` to `max`: 8 vertices, 12 facets.
Mesh MakeBlock(Vec3 min, Vec3 max);

// The facet count MakeSphere gives: 4 * r * (r - 1) for the ring count r >= 3 nearest the request.
uint32_t SphereFacetCount(uint32_t approx_facets);

// A UV sphere with r rings (latitude bands) and 2r segments, single-vertex poles, vertices on the
// sphere: 2r * (r - 1) + 2 vertices, 4r * (r - 1) facets.
Mesh MakeSphere(Vec3 center, double radius, uint32_t approx_facets);

// A cylinder along +z from `base_center`, caps fanned around centre vertices: 4 * segments facets.
Mesh MakeCylinder(Vec3 base_center, double radius, double height, uint32_t segments);

// A cone with apex at base_center + (0, 0, height), base fanned around a centre: 2 * segments
// facets.
Mesh MakeCone(Vec3 base_center, double radius, double height, uint32_t segments);

// A torus around the z axis through `center`: 2 * major_segments * minor_segments facets.
Mesh MakeTorus(Vec3 center, double major_radius, double minor_radius, uint32_t major_segments,
               uint32_t minor_segments);

// A box with a closed box-shaped void (min + wall .. max - wall): two shells, 16 vertices, 24
// facets.
Mesh MakeHollowBox(Vec3 min, Vec3 max, double wall);

// Two cubes of edge `size` sharing the face x = min.x + size (same diagonal): 12 vertices, 24
// facets.
Mesh MakeTouchingBlocks(Vec3 min, double size);

// A prism: the simple polygon given counter-clockwise in (x, z) extruded along y from y_min to
// y_max. Caps are ear-clipped. Any profile (a C, an S, a comb) becomes a closed single shell.
Mesh MakeExtrusionXZ(const std::vector<std::array<double, 2>>& polygon_xz, double y_min,
                     double y_max);

// A Y-shaped prism: the xz polygon (-1,0),(1,0),(1,2),(3,5),(1,5),(0,3),(-1,5),(-3,5),(-1,2) times
// `scale` from `origin`, y from origin.y - scale to origin.y + scale: 18 vertices, 32 facets.
Mesh MakeYBranch(Vec3 origin, double scale);

// Two cubes of edge `size`, the second moved by (size, size, 0), sharing one vertical edge that
// has 4 facets: 14 vertices, 24 facets.
Mesh MakeBowTie(Vec3 min, double size);

// MakeSphere with `holes` vertex-disjoint single-facet holes away from the pole fans, so it has
// 3 * holes open edges. Asserts when the sphere has too few facets for that many holes.
Mesh MakeSphereWithHoles(Vec3 center, double radius, uint32_t approx_facets, uint32_t holes);

// The thesis' demonstration parts (its Table 3.1), in millimetres, each one welded closed shell:
// a 2 x 1 x 0.25 in plate (x 0..2 in, y 0..1 in, z 0..0.25 in) carrying two features, one
// centred on each 1 x 1 in half of its top. Part A: a hemisphere of 0.5 in radius (left) and a
// boss of 0.5 in diameter, 0.5 in tall (right). Part B: a 0.5 in square pillar, 0.5 in tall
// (left), and a 45 degree cone of 0.5 in radius (right). The features' footprints are cut out of
// the plate's top, so the surface is one closed 2-manifold; the hemisphere and the cone touch the
// plate's edges, where their rims share the plate's vertices. Round shapes get `segments` around
// (rounded up to a multiple of 4, at least 8); the hemisphere segments / 4 rings.
Mesh MakeDemoPartA(uint32_t segments);
Mesh MakeDemoPartB(uint32_t segments);

// Moves every vertex by `offset`.
void Translate(Mesh& mesh, Vec3 offset);

// Appends `other` to `into` with its facet indices offset; does not weld.
void AppendMesh(Mesh& into, const Mesh& other);

}  // namespace fdm::mesh
