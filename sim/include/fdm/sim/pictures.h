// Pictures of a deposit, as SVG (millimetres, 1 mm = 10 px):
// - the side section: the deposit cut at y, each column's intervals drawn as filled bands, with
//   the mesh's section at the same y drawn over it as red lines when a mesh is given, so stairs
//   and cusps show against the drawn surface;
// - the top view: the height of each column's top, grey from the platform (dark) to the highest
//   (light), at most 512 pixels a side (columns are sampled when the deposit is larger).
//
// Thread-safety: pure.
#pragma once

#include <string>

#include "fdm/mesh/mesh.h"
#include "fdm/sim/deposit.h"

namespace fdm::sim {

// `mesh` may be null. `offset_mm` places the mesh as in VerifyOptions.
std::string SideSectionSvg(const Deposit& deposit, double y_mm, const mesh::Mesh* mesh,
                           mesh::Vec3 offset_mm);
std::string TopViewSvg(const Deposit& deposit);

}  // namespace fdm::sim
