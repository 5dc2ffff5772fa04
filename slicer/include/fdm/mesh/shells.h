// Shells: the connected pieces of a mesh (facets joined across paired edges), made consistently
// wound and oriented.
//
// OrientShells guarantees, for every orientable shell: neighbouring facets traverse their shared
// edge in opposite directions (facets that disagreed with the majority of their shell are
// flipped); a closed shell that no other closed shell encloses faces outward (positive signed
// volume), one enclosed by one other shell is a void and faces inward (negative volume), one
// inside a void faces outward again, and so on by nesting depth. Open shells are made consistent
// but keep the majority winding of the file, since an open shell has no inside.
//
// The shell id of every facet is kept: the slicer's multiple-part test compares them.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "fdm/common/large_vector.h"
#include "fdm/mesh/mesh.h"
#include "fdm/mesh/topology.h"

namespace fdm::mesh {

inline constexpr uint32_t kNoShell = UINT32_MAX;

struct Shell {
  uint32_t facet_count = 0;
  uint32_t open_sides = 0;  // facet sides with no neighbour (open or unpaired edges)
  bool orientable = true;   // false: no consistent winding exists (a Moebius-like shell)
  bool closed = false;      // orientable and every facet side has a neighbour
  double area_mm2 = 0.0;
  double volume_mm3 = 0.0;  // signed, after orienting: parts > 0, voids < 0; 0-ish when open
  Box3 bounds;
  uint32_t depth = 0;           // how many closed shells enclose this one
  uint32_t parent = kNoShell;   // the innermost closed shell enclosing this one
  uint32_t facets_flipped = 0;  // facets turned to agree with their neighbours
  bool reversed = false;        // the whole shell was turned to face the right way

  bool is_void() const { return closed && depth % 2 == 1; }
};

struct ShellSet {
  LargeVector<uint32_t> facet_shell;      // the shell of every facet
  std::vector<Shell> shells;              // ordered by their lowest facet index
  std::vector<uint32_t> shell_offsets;    // shell s's facets: facets_by_shell[offsets[s], [s+1])
  LargeVector<uint32_t> facets_by_shell;  // facet indices grouped by shell, increasing within

  std::span<const uint32_t> facets_of(uint32_t s) const {
    return {facets_by_shell.data() + shell_offsets[s], shell_offsets[s + 1] - shell_offsets[s]};
  }
};

// Finds the shells of `mesh` and orients them as described above, flipping facets in `mesh` and
// keeping `topology` in step. REQUIRES: topology was built from mesh.
ShellSet OrientShells(Mesh& mesh, MeshTopology& topology);

// The generalised winding number of the closed, consistently oriented `shell` around `p`: +-1
// inside, 0 outside, fractional on or near its surface. O(facets of the shell).
double WindingNumber(const Mesh& mesh, const ShellSet& shells, uint32_t shell, Vec3 p);

}  // namespace fdm::mesh
