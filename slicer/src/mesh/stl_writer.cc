#include "fdm/mesh/stl_writer.h"

#include <fmt/format.h>

#include <charconv>
#include <cstring>
#include <iterator>

#include "fdm/common/atomic_file.h"

namespace fdm::mesh {
namespace {

void AppendFloat(std::string& out, double value) {
  float f = static_cast<float>(value);
  char b[4];
  std::memcpy(b, &f, 4);
  out.append(b, 4);
}

void AppendBinary(std::string& out, const Mesh& mesh, const StlWriteOptions& options) {
  const double per_unit = MillimetresPer(options.units);
  std::string header = options.solid_name.substr(0, 80);
  header.resize(80, ' ');
  out += header;
  uint32_t count = static_cast<uint32_t>(mesh.facets.size());
  char c[4];
  std::memcpy(c, &count, 4);
  out.append(c, 4);
  out.reserve(out.size() + size_t{count} * 50);
  for (uint32_t f = 0; f < count; ++f) {
    Vec3 n = FacetNormal(mesh, f);
    AppendFloat(out, n.x);
    AppendFloat(out, n.y);
    AppendFloat(out, n.z);
    for (int k = 0; k < 3; ++k) {
      Vec3 p = mesh.corner(f, k) / per_unit;
      AppendFloat(out, p.x);
      AppendFloat(out, p.y);
      AppendFloat(out, p.z);
    }
    out.append(2, '\0');
  }
}

// The shortest decimal text that reads back as exactly `value`.
void AppendShortest(std::string& out, double value) {
  char buf[32];
  std::to_chars_result r = std::to_chars(buf, buf + sizeof buf, value);
  out.append(buf, r.ptr);
}

void AppendAscii(std::string& out, const Mesh& mesh, const StlWriteOptions& options) {
  const double per_unit = MillimetresPer(options.units);
  out += "solid " + options.solid_name + "\n";
  for (uint32_t f = 0; f < mesh.facets.size(); ++f) {
    Vec3 n = FacetNormal(mesh, f);
    fmt::format_to(std::back_inserter(out), "  facet normal {:.9g} {:.9g} {:.9g}\n    outer loop\n",
                   n.x, n.y, n.z);
    for (int k = 0; k < 3; ++k) {
      Vec3 p = mesh.corner(f, k) / per_unit;
      out += "      vertex ";
      AppendShortest(out, p.x);
      out += ' ';
      AppendShortest(out, p.y);
      out += ' ';
      AppendShortest(out, p.z);
      out += '\n';
    }
    out += "    endloop\n  endfacet\n";
  }
  out += "endsolid " + options.solid_name + "\n";
}

}  // namespace

std::string StlBytes(const Mesh& mesh, const StlWriteOptions& options) {
  std::string out;
  if (options.format == StlFormat::kBinary) {
    AppendBinary(out, mesh, options);
  } else {
    AppendAscii(out, mesh, options);
  }
  return out;
}

Status WriteStlFile(const std::string& path, const Mesh& mesh, const StlWriteOptions& options) {
  return WriteFileAtomically(path, StlBytes(mesh, options));
}

}  // namespace fdm::mesh
