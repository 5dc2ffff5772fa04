#include "fdm/mesh/mesh.h"

namespace fdm::mesh {

Box3 Bounds(const Mesh& mesh) {
  Box3 box;
  for (const Vec3& v : mesh.vertices) box.Add(v);
  return box;
}

}  // namespace fdm::mesh
