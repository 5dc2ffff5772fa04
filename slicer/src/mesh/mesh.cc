#include "fdm/mesh/mesh.h"

#include <cassert>

namespace fdm::mesh {

void RemoveFacets(Mesh& mesh, const std::vector<uint32_t>& facets) {
  std::vector<bool> remove(mesh.facets.size(), false);
  for (uint32_t f : facets) {
    assert(f < mesh.facets.size());
    remove[f] = true;
  }
  size_t out = 0;
  for (size_t f = 0; f < mesh.facets.size(); ++f) {
    if (!remove[f]) mesh.facets[out++] = mesh.facets[f];
  }
  mesh.facets.resize(out);
}

Box3 Bounds(const Mesh& mesh) {
  Box3 box;
  for (const Vec3& v : mesh.vertices) box.Add(v);
  return box;
}

}  // namespace fdm::mesh
