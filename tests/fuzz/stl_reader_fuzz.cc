// Fuzz target: arbitrary bytes through the STL reader and, when they parse, through welding,
// topology, orientation and hole filling. Checks the invariants the slicer relies on.
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "fdm/mesh/mesh_loader.h"
#include "fdm/mesh/stl_reader.h"

namespace {

void Check(bool ok) {
  if (!ok) std::abort();
}

void CheckInvariants(const fdm::mesh::PreparedMesh& part) {
  using namespace fdm::mesh;
  const uint32_t nf = static_cast<uint32_t>(part.mesh.facets.size());
  Check(part.topology.facet_count() == nf);
  Check(part.shells.facet_shell.size() == nf);
  for (uint32_t f = 0; f < nf; ++f) {
    const Facet& fc = part.mesh.facets[f];
    Check(fc[0] != fc[1] && fc[1] != fc[2] && fc[0] != fc[2]);
    for (uint32_t k = 0; k < 3; ++k) {
      SideRef n = part.topology.neighbor(f, k);
      if (!n.valid()) continue;
      Check(n.facet() < nf);
      Check(part.topology.neighbor(n.facet(), n.side()) == SideRef(f, k));
      Check(part.topology.facet_edge(f, k) == part.topology.facet_edge(n.facet(), n.side()));
      Check(part.shells.facet_shell[f] == part.shells.facet_shell[n.facet()]);
      if (part.shells.shells[part.shells.facet_shell[f]].orientable) {
        // Consistent winding: the two sides run in opposite directions.
        Check(fc[k] == part.mesh.facets[n.facet()][(n.side() + 1) % 3]);
      }
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string_view bytes(reinterpret_cast<const char*>(data), size);
  auto file = fdm::mesh::ReadStlBytes(bytes, "fuzz.stl");
  if (!file) return 0;
  for (bool repair : {false, true}) {
    fdm::mesh::MeshLoadOptions options;
    options.repair = repair;
    auto part = fdm::mesh::PrepareMesh(file->soup, file->info, "fuzz.stl", options);
    if (part) CheckInvariants(*part);
  }
  return 0;
}
