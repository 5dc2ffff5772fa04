#include "fdm/slicer/build_layout.h"

#include <fmt/format.h>

#include "fdm/common/union_find.h"

namespace fdm::slicer {
namespace {

std::string Mm(double v) { return fmt::format("{:.3f}mm", v); }

}  // namespace

Result<Build> LayOutBuild(std::vector<PartPlacement> parts, const LayoutOptions& options) {
  if (parts.empty()) return Status::InvalidArgument("a build needs at least one part");
  Build build;
  double cursor_x = 0.0;
  mesh::Mesh& joined = build.mesh.mesh;
  for (PartPlacement& p : parts) {
    const mesh::Mesh& m = p.part.mesh;
    if (m.facets.empty()) return Status::DataError(p.name + ": the part has no facets");
    const mesh::Box3 box = mesh::Bounds(m);
    mesh::Vec3 offset;
    if (p.corner_mm) {
      offset = *p.corner_mm - box.min;
    } else {
      offset = {cursor_x - box.min.x, -box.min.y, -box.min.z};
      cursor_x += box.size().x + options.gap.mm();
    }
    PlacedPart placed;
    placed.name = p.name;
    placed.offset_mm = offset;
    placed.bounds_mm = {box.min + offset, box.max + offset};
    placed.first_facet = static_cast<uint32_t>(joined.facets.size());
    placed.facet_count = static_cast<uint32_t>(m.facets.size());
    placed.report = std::move(p.part.report);
    const char* axis_names[3] = {"x", "y", "z"};
    for (int a = 0; a < 3; ++a) {
      const double lo = placed.bounds_mm.min[a], hi = placed.bounds_mm.max[a];
      const double limit = a == 0   ? options.envelope_mm.x
                           : a == 1 ? options.envelope_mm.y
                                    : options.envelope_mm.z;
      if (lo < -1e-9 || hi > limit + 1e-9) {
        return Status::DataError(
            fmt::format("{}: placed part spans {} {:.3f}mm .. {:.3f}mm, outside the envelope 0 "
                        ".. {:.3f}mm",
                        p.name, axis_names[a], lo, hi, limit));
      }
    }
    if (placed.bounds_mm.min.z > 1e-9) {
      return Status::DataError(p.name + ": placed with its lowest point " +
                               Mm(placed.bounds_mm.min.z) +
                               " above the platform, it would be built on nothing; place it at "
                               "z 0 (or leave z out)");
    }
    const uint32_t base = static_cast<uint32_t>(joined.vertices.size());
    for (const mesh::Vec3& v : m.vertices) joined.vertices.push_back(v + offset);
    for (const mesh::Facet& f : m.facets) {
      joined.facets.push_back({f[0] + base, f[1] + base, f[2] + base});
    }
    build.parts.push_back(std::move(placed));
  }
  build.mesh.topology = mesh::MeshTopology::Build(joined);
  build.mesh.shells = mesh::OrientShells(joined, build.mesh.topology);
  build.mesh.report.source = "build";
  build.shell_part.resize(build.mesh.shells.shells.size());
  for (uint32_t s = 0; s < build.shell_part.size(); ++s) {
    const uint32_t first = build.mesh.shells.facets_of(s)[0];
    uint32_t part = 0;
    while (part + 1 < build.parts.size() && build.parts[part + 1].first_facet <= first) ++part;
    build.shell_part[s] = part;
  }
  return build;
}

Status OverlapError(const Build& build, const std::vector<PartOverlap>& overlaps) {
  if (overlaps.empty()) return Status::Ok();
  const PartOverlap& o = overlaps.front();
  auto name = [&](uint32_t part) {
    return part < build.parts.size() ? build.parts[part].name : "part " + std::to_string(part);
  };
  std::string m = "parts '" + name(o.part_a) + "' and '" + name(o.part_b) +
                  "' overlap: their solids share x " + Mm(o.bounds.min.x) + " .. " +
                  Mm(o.bounds.max.x) + ", y " + Mm(o.bounds.min.y) + " .. " + Mm(o.bounds.max.y) +
                  ", z " + Mm(o.bounds.min.z) + " .. " + Mm(o.bounds.max.z);
  if (overlaps.size() > 1) {
    m += " (and " + std::to_string(overlaps.size() - 1) + " more pair" +
         (overlaps.size() > 2 ? "s" : "") + ")";
  }
  m += "; place them apart, or allow the overlap to build their union";
  return Status::DataError(std::move(m));
}

std::vector<uint32_t> UniteOverlappingParts(const Build& build,
                                            const std::vector<PartOverlap>& overlaps) {
  UnionFind parts(build.parts.size());
  for (const PartOverlap& o : overlaps) {
    if (o.part_a < parts.size() && o.part_b < parts.size()) parts.Union(o.part_a, o.part_b);
  }
  std::vector<uint32_t> shell_part = build.shell_part;
  for (uint32_t& p : shell_part) {
    if (p < parts.size()) p = parts.Find(p);
  }
  return shell_part;
}

}  // namespace fdm::slicer
