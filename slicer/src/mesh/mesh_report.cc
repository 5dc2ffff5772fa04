#include "fdm/mesh/mesh_report.h"

#include <fmt/format.h>

#include <iterator>

namespace fdm::mesh {
namespace {

template <typename... T>
void Appendf(std::string& out, fmt::format_string<T...> format, T&&... args) {
  fmt::format_to(std::back_inserter(out), format, std::forward<T>(args)...);
}

std::string ShellRole(const Shell& s) {
  if (!s.orientable) return "non-orientable";
  if (!s.closed) return "open";
  return s.is_void() ? "void" : "part";
}

void WriteBox(JsonWriter& json, const Box3& box) {
  json.BeginObject();
  json.Key("min").BeginArray().Number(box.min.x).Number(box.min.y).Number(box.min.z).EndArray();
  json.Key("max").BeginArray().Number(box.max.x).Number(box.max.y).Number(box.max.z).EndArray();
  json.EndObject();
}

}  // namespace

std::string FormatMeshReport(const PreparedMesh& part, LengthUnit units) {
  const MeshReport& r = part.report;
  const double s = 1.0 / MillimetresPer(units);
  const std::string_view u = LengthUnitSymbol(units);
  std::string out;
  Appendf(out, "{}\n", r.source);
  Appendf(out, "  format     {} STL, {} bytes, read in {}\n", StlFormatName(r.stl.format),
          r.stl.file_bytes, LengthUnitSymbol(r.stl.units));
  for (const std::string& name : r.stl.solid_names) Appendf(out, "  solid      \"{}\"\n", name);
  Appendf(out, "  facets     {} read, {} degenerate and {} duplicate removed", r.weld.facets_in,
          r.weld.degenerate_facets_removed, r.duplicate_facets_removed);
  if (r.repair_requested) Appendf(out, ", {} added by repair", r.holes.facets_added);
  Appendf(out, ": {} in the mesh\n", part.mesh.facets.size());
  Appendf(out, "  vertices   {} (welded from {} corners; {} merged within tolerance)\n",
          part.mesh.vertices.size(), r.weld.corners_in, r.weld.vertices_merged_by_tolerance);
  Appendf(out, "  edges      {}: {} open, {} non-manifold\n", r.edges, r.open_edges,
          r.nonmanifold_edges);
  Appendf(out, "  normals    {} stated against the winding, {} zero, {} not a number\n",
          r.stl.normals_disagreeing, r.stl.normals_zero, r.stl.normals_invalid);
  Appendf(out,
          "  winding    {} facets flipped to agree with their neighbours, {} shells turned to "
          "face outward\n",
          r.facets_flipped, r.shells_reversed);
  if (r.repair_requested) {
    Appendf(out, "  repair     {} holes closed with {} facets, {} left open\n",
            r.holes.filled.size(), r.holes.facets_added, r.holes.left_open.size());
    for (const HoleRecord& h : r.holes.filled) {
      Appendf(out,
              "             closed a {}-edge hole in shell {} at ({:.4f}, {:.4f}, {:.4f}) {}\n",
              h.edges, h.shell, h.centroid.x * s, h.centroid.y * s, h.centroid.z * s, u);
    }
    for (const HoleRecord& h : r.holes.left_open) {
      Appendf(out,
              "             left a {}-edge hole in shell {} at ({:.4f}, {:.4f}, {:.4f}) {}: {}\n",
              h.edges, h.shell, h.centroid.x * s, h.centroid.y * s, h.centroid.z * s, u, h.reason);
    }
  }
  Box3 all = Bounds(part.mesh);
  if (!all.empty()) {
    Vec3 size = all.size() * s;
    Appendf(out, "  size       {:.4f} x {:.4f} x {:.4f} {}\n", size.x, size.y, size.z, u);
  }
  Appendf(out, "  watertight {}\n", part.watertight() ? "yes" : "no");
  Appendf(out, "  shells     {}\n", part.shells.shells.size());
  const double s2 = s * s, s3 = s2 * s;
  for (uint32_t i = 0; i < part.shells.shells.size(); ++i) {
    const Shell& sh = part.shells.shells[i];
    Appendf(out, "    #{:<3} {:<14} {:>8} facets  area {:.4f} {}2  volume {:.4f} {}3", i,
            ShellRole(sh), sh.facet_count, sh.area_mm2 * s2, u, sh.volume_mm3 * s3, u);
    if (sh.parent != kNoShell) Appendf(out, "  inside #{}", sh.parent);
    Appendf(out, "\n          bounds ({:.4f}, {:.4f}, {:.4f}) .. ({:.4f}, {:.4f}, {:.4f}) {}\n",
            sh.bounds.min.x * s, sh.bounds.min.y * s, sh.bounds.min.z * s, sh.bounds.max.x * s,
            sh.bounds.max.y * s, sh.bounds.max.z * s, u);
  }
  for (const std::string& w : r.warnings) Appendf(out, "  warning: {}\n", w);
  return out;
}

void WriteMeshReportJson(const PreparedMesh& part, JsonWriter& json) {
  const MeshReport& r = part.report;
  json.BeginObject();
  json.Member("source", r.source);
  json.Member("format", StlFormatName(r.stl.format));
  json.Member("file_bytes", r.stl.file_bytes);
  json.Member("units_read", LengthUnitSymbol(r.stl.units));
  json.Key("solid_names").BeginArray();
  for (const std::string& n : r.stl.solid_names) json.String(n);
  json.EndArray();
  json.Key("facets").BeginObject();
  json.Member("read", r.weld.facets_in);
  json.Member("degenerate_removed", r.weld.degenerate_facets_removed);
  json.Member("duplicate_removed", r.duplicate_facets_removed);
  json.Member("zero_area", r.weld.zero_area_facets);
  json.Member("kept", static_cast<uint64_t>(part.mesh.facets.size()));
  json.EndObject();
  json.Key("vertices").BeginObject();
  json.Member("count", static_cast<uint64_t>(part.mesh.vertices.size()));
  json.Member("corners_read", r.weld.corners_in);
  json.Member("merged_within_tolerance", r.weld.vertices_merged_by_tolerance);
  json.EndObject();
  json.Key("edges").BeginObject();
  json.Member("count", r.edges);
  json.Member("open", r.open_edges);
  json.Member("non_manifold", r.nonmanifold_edges);
  json.Member("unpaired_sides", r.unpaired_sides);
  json.EndObject();
  json.Key("normals").BeginObject();
  json.Member("against_winding", r.stl.normals_disagreeing);
  json.Member("zero", r.stl.normals_zero);
  json.Member("not_a_number", r.stl.normals_invalid);
  json.EndObject();
  json.Member("facets_flipped", r.facets_flipped);
  json.Member("shells_reversed", r.shells_reversed);
  json.Member("watertight", part.watertight());
  if (r.repair_requested) {
    json.Key("repair").BeginObject();
    json.Member("facets_added", r.holes.facets_added);
    json.Member("vertices_added", r.holes.vertices_added);
    for (int filled = 1; filled >= 0; --filled) {
      json.Key(filled ? "holes_closed" : "holes_left_open").BeginArray();
      for (const HoleRecord& h : filled ? r.holes.filled : r.holes.left_open) {
        json.BeginObject();
        json.Member("shell", h.shell);
        json.Member("edges", h.edges);
        json.Member("facets_added", h.facets_added);
        json.Key("centroid_mm").BeginArray();
        json.Number(h.centroid.x).Number(h.centroid.y).Number(h.centroid.z).EndArray();
        if (!h.reason.empty()) json.Member("reason", h.reason);
        json.EndObject();
      }
      json.EndArray();
    }
    json.EndObject();
  }
  json.Key("shells").BeginArray();
  for (uint32_t i = 0; i < part.shells.shells.size(); ++i) {
    const Shell& sh = part.shells.shells[i];
    json.BeginObject();
    json.Member("id", i);
    json.Member("role", ShellRole(sh));
    json.Member("facets", sh.facet_count);
    json.Member("closed", sh.closed);
    json.Member("orientable", sh.orientable);
    json.Member("open_sides", sh.open_sides);
    json.Member("area_mm2", sh.area_mm2);
    json.Member("volume_mm3", sh.volume_mm3);
    json.Key("bounds_mm");
    WriteBox(json, sh.bounds);
    json.Member("depth", sh.depth);
    json.Key("parent");
    if (sh.parent == kNoShell) {
      json.Null();
    } else {
      json.UInt(sh.parent);
    }
    json.Member("facets_flipped", sh.facets_flipped);
    json.Member("reversed", sh.reversed);
    json.EndObject();
  }
  json.EndArray();
  json.Key("warnings").BeginArray();
  for (const std::string& w : r.warnings) json.String(w);
  json.EndArray();
  json.EndObject();
}

}  // namespace fdm::mesh
