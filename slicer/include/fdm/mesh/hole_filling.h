// Hole filling: closes simple holes, i.e. loops of open edges in which every vertex has exactly
// one open edge in and one out. Each loop is triangulated by ear clipping in the plane that best
// fits it (Newell's normal); a loop that does not project to a simple polygon gets a fan around
// a new vertex at its centroid. New facets follow the winding of the facets around the hole.
// Holes that are not simple, or whose filling would duplicate an existing facet (a lone sheet),
// are left open and listed with the reason.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "fdm/mesh/mesh.h"
#include "fdm/mesh/shells.h"
#include "fdm/mesh/topology.h"

namespace fdm::mesh {

struct HoleFillOptions {
  uint32_t max_edges = 0;  // leave holes with more open edges than this; 0 means no limit
};

struct HoleRecord {
  uint32_t shell = kNoShell;
  uint32_t edges = 0;
  uint32_t facets_added = 0;  // 0 for a hole left open
  Vec3 centroid;              // millimetres
  std::string reason;         // why it was left open; empty when filled
};

struct HoleFillReport {
  std::vector<HoleRecord> filled;
  std::vector<HoleRecord> left_open;
  uint64_t facets_added = 0;
  uint64_t vertices_added = 0;
};

// Fills the simple holes of `mesh` by appending facets (and centroid vertices). The topology and
// shells describe the mesh before filling; rebuild them afterwards.
HoleFillReport FillHoles(Mesh& mesh, const MeshTopology& topology, const ShellSet& shells,
                         const HoleFillOptions& options = {});

}  // namespace fdm::mesh
