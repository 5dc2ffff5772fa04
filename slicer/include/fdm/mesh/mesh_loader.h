// Loading a part: read the STL, weld, build the topology, orient the shells and, on request,
// close simple holes. The result keeps everything the slicer needs (the mesh, its topology and
// the shell of every facet) together with a report of what was found and changed.
#pragma once

#include <string>
#include <vector>

#include "fdm/common/result.h"
#include "fdm/mesh/hole_filling.h"
#include "fdm/mesh/mesh.h"
#include "fdm/mesh/shells.h"
#include "fdm/mesh/stl_reader.h"
#include "fdm/mesh/topology.h"
#include "fdm/mesh/weld.h"

namespace fdm::mesh {

struct MeshLoadOptions {
  StlReadOptions stl;
  WeldOptions weld;
  bool repair = false;  // close simple holes (then rebuild topology and shells)
  HoleFillOptions holes;
};

// Everything learnt while loading, for `fdmctl info` and the job log.
struct MeshReport {
  std::string source;  // file name, or what stood in for it
  StlReadInfo stl;
  WeldReport weld;
  uint64_t duplicate_facets_removed = 0;  // same three vertices in the same cyclic order
  uint64_t edges = 0;
  uint64_t open_edges = 0;
  uint64_t nonmanifold_edges = 0;
  uint64_t unpaired_sides = 0;  // facet sides on non-manifold edges left without a partner
  uint64_t facets_flipped = 0;
  uint32_t shells_reversed = 0;
  bool repair_requested = false;
  HoleFillReport holes;
  std::vector<std::string> warnings;  // the reader's, then the topology's
};

// A part ready for slicing. Invariants: topology was built from mesh; shells.facet_shell has one
// entry per facet; every orientable shell is consistently wound and oriented (shells.h).
struct PreparedMesh {
  Mesh mesh;
  MeshTopology topology;
  ShellSet shells;
  MeshReport report;

  // True when every shell is closed and orientable: each facet side pairs with exactly one other
  // (shells that merely touch along edges or faces are still watertight).
  bool watertight() const;
};

// Reads and prepares the STL file at `path`.
Result<PreparedMesh> LoadMesh(const std::string& path, const MeshLoadOptions& options = {});

// Prepares facets that are already in memory. `info` describes where they came from.
Result<PreparedMesh> PrepareMesh(const TriangleSoup& soup, const StlReadInfo& info,
                                 std::string source, const MeshLoadOptions& options = {});

// Prepares an indexed mesh (e.g. a generated one) as if it had been read from a file.
Result<PreparedMesh> PrepareMesh(const Mesh& mesh, std::string source,
                                 const MeshLoadOptions& options = {});

}  // namespace fdm::mesh
