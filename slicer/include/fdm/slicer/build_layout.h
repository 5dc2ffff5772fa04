// Placing several parts in the build envelope as one build. Each part is loaded and prepared on
// its own (so its report is its own), moved to its place, and the meshes are joined without
// re-welding: parts that touch stay separate shells. The shell of every facet maps back to its
// part, which is what the multiple-part test and the per-part statistics use.
//
// Placement is explicit (where each part's bounding-box minimum corner goes) or automatic: parts
// stand on z = 0 in a row along +x, `gap` apart, starting at x = y = 0. Either way the
// build must fit the envelope (the FDM 1600's is 10 x 10 x 10 in); if it does not, the error
// names the part and the axis.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "fdm/common/result.h"
#include "fdm/common/units.h"
#include "fdm/mesh/mesh_loader.h"

namespace fdm::slicer {

struct PartPlacement {
  std::string name;  // for messages and labels (the file name)
  mesh::PreparedMesh part;
  std::optional<mesh::Vec3> corner_mm;  // where its box's min corner goes; none: automatic
};

struct LayoutOptions {
  Length gap = Length::In(0.25);  // between automatically placed parts
  mesh::Vec3 envelope_mm{254.0, 254.0, 254.0};
};

struct PlacedPart {
  std::string name;
  mesh::Vec3 offset_mm;  // what was added to the part's own coordinates
  mesh::Box3 bounds_mm;  // where it ended up
  uint32_t first_facet = 0;
  uint32_t facet_count = 0;
  mesh::MeshReport report;
};

struct Build {
  mesh::PreparedMesh mesh;  // all parts, placed
  std::vector<PlacedPart> parts;
  std::vector<uint32_t> shell_part;  // for every shell of `mesh`, its part
};

// Places the parts and joins them. InvalidArgument for no parts; DataError for a part with no
// facets or a build that leaves the envelope.
Result<Build> LayOutBuild(std::vector<PartPlacement> parts, const LayoutOptions& options = {});

}  // namespace fdm::slicer
