// TriangleSoup: facets exactly as a file listed them, before any welding or repair.
// Three corners per facet, in millimetres, in the file's winding order.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "fdm/common/large_vector.h"
#include "fdm/mesh/vec3.h"

namespace fdm::mesh {

struct TriangleSoup {
  LargeVector<Vec3> corners;  // facet i is corners[3i], corners[3i+1], corners[3i+2]

  size_t facet_count() const { return corners.size() / 3; }
  void AddFacet(Vec3 a, Vec3 b, Vec3 c) {
    corners.push_back(a);
    corners.push_back(b);
    corners.push_back(c);
  }
};

}  // namespace fdm::mesh
