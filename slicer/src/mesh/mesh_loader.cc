#include "fdm/mesh/mesh_loader.h"

namespace fdm::mesh {
namespace {

void BuildTopologyAndShells(PreparedMesh& part) {
  part.topology = MeshTopology::Build(part.mesh);
  part.shells = OrientShells(part.mesh, part.topology);
}

void Summarise(PreparedMesh& part) {
  MeshReport& r = part.report;
  r.edges = part.topology.edge_count();
  r.open_edges = part.topology.open_edges().size();
  r.nonmanifold_edges = part.topology.nonmanifold_edges().size();
  r.unpaired_sides = part.topology.unpaired_sides();
  r.facets_flipped = 0;
  r.shells_reversed = 0;
  for (const Shell& s : part.shells.shells) {
    r.facets_flipped += s.facets_flipped;
    r.shells_reversed += s.reversed;
  }
  if (part.mesh.facets.empty()) r.warnings.push_back("the mesh has no facets");
  if (r.open_edges > 0) {
    r.warnings.push_back(std::to_string(r.open_edges) + " open edges: the surface has holes" +
                         (r.repair_requested ? "" : " (--repair closes simple ones)"));
  }
  if (r.nonmanifold_edges > 0) {
    r.warnings.push_back(
        std::to_string(r.nonmanifold_edges) + " non-manifold edges (shared by more than two " +
        "facets)" +
        (r.unpaired_sides == 0
             ? ": shells touch there, each facet still pairs with one of its own shell"
             : ": " + std::to_string(r.unpaired_sides) + " facet sides there have no partner"));
  }
  for (uint32_t s = 0; s < part.shells.shells.size(); ++s) {
    if (!part.shells.shells[s].orientable) {
      r.warnings.push_back("shell " + std::to_string(s) +
                           " is not orientable: no winding makes its facets agree");
    }
  }
}

Result<PreparedMesh> Prepare(Mesh mesh, MeshReport report, const MeshLoadOptions& options) {
  PreparedMesh part;
  part.mesh = std::move(mesh);
  part.report = std::move(report);
  part.report.repair_requested = options.repair;
  part.topology = MeshTopology::Build(part.mesh);
  if (std::vector<uint32_t> dups = FindDuplicateFacets(part.mesh, part.topology); !dups.empty()) {
    RemoveFacets(part.mesh, dups);
    part.report.duplicate_facets_removed = dups.size();
    part.topology = MeshTopology::Build(part.mesh);
  }
  part.shells = OrientShells(part.mesh, part.topology);
  if (options.repair && !part.topology.open_edges().empty()) {
    part.report.holes = FillHoles(part.mesh, part.topology, part.shells, options.holes);
    if (part.report.holes.facets_added > 0) BuildTopologyAndShells(part);
  }
  Summarise(part);
  return part;
}

}  // namespace

bool PreparedMesh::watertight() const {
  if (topology.unpaired_sides() > 0 || shells.shells.empty()) return false;
  for (const Shell& s : shells.shells) {
    if (!s.closed) return false;
  }
  return true;
}

Result<PreparedMesh> PrepareMesh(const TriangleSoup& soup, const StlReadInfo& info,
                                 std::string source, const MeshLoadOptions& options) {
  MeshReport report;
  report.source = std::move(source);
  report.stl = info;
  report.warnings = info.warnings;
  Result<Mesh> mesh = WeldSoup(soup, options.weld, &report.weld);
  if (!mesh) return mesh.error().WithContext(report.source);
  return Prepare(std::move(*mesh), std::move(report), options);
}

Result<PreparedMesh> PrepareMesh(const Mesh& mesh, std::string source,
                                 const MeshLoadOptions& options) {
  TriangleSoup soup;
  soup.corners.reserve(mesh.facets.size() * 3);
  for (const Facet& f : mesh.facets) {
    soup.AddFacet(mesh.vertices[f[0]], mesh.vertices[f[1]], mesh.vertices[f[2]]);
  }
  StlReadInfo info;
  return PrepareMesh(soup, info, std::move(source), options);
}

Result<PreparedMesh> LoadMesh(const std::string& path, const MeshLoadOptions& options) {
  MeshReport report;
  report.source = path;
  // Facets go straight from the mapped file into the welder: no soup is built.
  Welder welder;
  Result<StlReadInfo> info = ReadStlFile(path, options.stl, welder);
  if (!info) return info.error();
  report.stl = std::move(*info);
  report.warnings = report.stl.warnings;
  Result<Mesh> mesh = welder.Finish(options.weld, &report.weld);
  if (!mesh) return mesh.error().WithContext(path);
  return Prepare(std::move(*mesh), std::move(report), options);
}

}  // namespace fdm::mesh
