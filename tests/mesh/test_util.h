// Helpers shared by the mesh tests.
#pragma once

#include <unistd.h>

#include <gtest/gtest.h>
#include <string>

#include <algorithm>
#include <array>
#include <string>
#include <vector>

#include "../support/value_or_fail.h"
#include "fdm/mesh/mesh.h"
#include "fdm/mesh/mesh_loader.h"
#include "fdm/mesh/triangle_soup.h"

namespace fdm::mesh::testing {

// A path in the test temporary directory that no other test process uses at the same time.
inline std::string UniqueTempPath(const std::string& name) {
  return ::testing::TempDir() + name + "." + std::to_string(::getpid());
}

inline TriangleSoup SoupOf(const Mesh& m) {
  TriangleSoup soup;
  for (const Facet& f : m.facets) {
    soup.AddFacet(m.vertices[f[0]], m.vertices[f[1]], m.vertices[f[2]]);
  }
  return soup;
}

inline PreparedMesh Prepare(const Mesh& m, const MeshLoadOptions& options = {}) {
  return fdm::test_support::ValueOrFail(PrepareMesh(m, "generated", options), "preparing a mesh");
}

// Volume by the divergence theorem with the field (0, 0, z): a different formula from the
// signed-tetrahedron sum the library uses, so it checks it independently.
inline double ZProjectedVolume(const Mesh& m) {
  double v = 0.0;
  for (uint32_t f = 0; f < m.facets.size(); ++f) {
    Vec3 a = m.corner(f, 0), b = m.corner(f, 1), c = m.corner(f, 2);
    double projected_area = 0.5 * ((b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y));
    v += projected_area * (a.z + b.z + c.z) / 3.0;
  }
  return v;
}

// Every facet as its three corner points, rotated to start at the smallest, then sorted: equal
// for two meshes with the same geometry and winding whatever their vertex and facet order.
inline std::vector<std::array<double, 9>> Signature(const Mesh& m) {
  std::vector<std::array<double, 9>> out;
  for (uint32_t f = 0; f < m.facets.size(); ++f) {
    std::array<std::array<double, 3>, 3> c;
    for (int k = 0; k < 3; ++k) c[k] = {m.corner(f, k).x, m.corner(f, k).y, m.corner(f, k).z};
    int first = static_cast<int>(std::min_element(c.begin(), c.end()) - c.begin());
    std::array<double, 9> s;
    for (int k = 0; k < 3; ++k) {
      for (int j = 0; j < 3; ++j) s[3 * k + j] = c[(first + k) % 3][j];
    }
    out.push_back(s);
  }
  std::sort(out.begin(), out.end());
  return out;
}

// True when every paired side's neighbour points back and runs the other way.
inline bool ConsistentlyWound(const PreparedMesh& p) {
  for (uint32_t f = 0; f < p.mesh.facets.size(); ++f) {
    for (uint32_t k = 0; k < 3; ++k) {
      SideRef n = p.topology.neighbor(f, k);
      if (!n.valid()) continue;
      if (!(p.topology.neighbor(n.facet(), n.side()) == SideRef(f, k))) return false;
      if (p.mesh.facets[f][k] != p.mesh.facets[n.facet()][(n.side() + 1) % 3]) return false;
    }
  }
  return true;
}

}  // namespace fdm::mesh::testing
