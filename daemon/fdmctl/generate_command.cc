// fdmctl generate: writes a procedurally generated test part as STL.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <map>

#include "args.h"
#include "commands.h"
#include "fdm/common/units.h"
#include "fdm/mesh/mesh_generators.h"
#include "fdm/mesh/stl_writer.h"

namespace fdm::cli {
namespace {

using mesh::Mesh;
using mesh::Vec3;

const std::vector<FlagSpec> kFlags = {
    {"out", true, "the STL file to write (required)", "FILE"},
    {"size", true, "overall size, e.g. 20mm or 1in: diameter, or edge of a block (default 20mm)",
     "LENGTH"},
    {"facets", true, "about how many facets a sphere has (default 5000)", "N"},
    {"segments", true, "segments around round shapes other than spheres (default 64)", "N"},
    {"ascii", false, "write ASCII STL instead of binary", ""},
    {"units", true, "unit the file's numbers are written in: mm (default) or in", "UNIT"},
};

constexpr const char* kHelp =
    "Usage: fdmctl generate SHAPE --out FILE [OPTIONS]\n"
    "\n"
    "Writes a generated part with exact topology, for trying the slicer and for tests.\n"
    "Shapes: sphere, block, cylinder, cone (45 degrees), torus, hollow-box (a void inside),\n"
    "touching-blocks (two shells sharing a face), y-branch (one stem, two arms), bow-tie (two\n"
    "blocks sharing an edge), sphere-with-holes (three facets missing), and the thesis' demo\n"
    "parts demo-a (a 2 x 1 x 0.25 in plate with a hemisphere and a boss) and demo-b (the plate\n"
    "with a square pillar and a 45 degree cone), at their own size (--size does not apply).\n"
    "All shapes stand on z = 0 with their footprint centred on x = y = 0 where sensible.\n"
    "\n";

Result<uint32_t> ParseCount(const Args& args, const std::string& flag, uint32_t fallback) {
  auto v = args.Get(flag);
  if (!v) return fallback;
  char* end = nullptr;
  unsigned long n = std::strtoul(v->c_str(), &end, 10);
  if (v->empty() || *end != '\0' || n == 0 || n > 200'000'000) {
    return Status::InvalidArgument("--" + flag + ": '" + *v +
                                   "' is not a whole number from 1 to 200000000");
  }
  return static_cast<uint32_t>(n);
}

Result<Mesh> MakeShape(const std::string& shape, double size, uint32_t facets, uint32_t segs) {
  const double r = size / 2;
  const std::map<std::string, std::function<Mesh()>> shapes = {
      {"sphere",
       [&] {
         return mesh::MakeSphere({0, 0, r}, r, facets);
       }},
      {"block",
       [&] {
         return mesh::MakeBlock({-r, -r, 0}, {r, r, size});
       }},
      {"cylinder",
       [&] {
         return mesh::MakeCylinder({0, 0, 0}, r, size, segs);
       }},
      {"cone",
       [&] {
         return mesh::MakeCone({0, 0, 0}, r, r, segs);
       }},
      {"torus",
       [&] {
         return mesh::MakeTorus({0, 0, size / 8}, size * 3 / 8, size / 8, segs,
                                std::max<uint32_t>(8, segs / 2));
       }},
      {"hollow-box",
       [&] {
         return mesh::MakeHollowBox({-r, -r, 0}, {r, r, size}, size / 5);
       }},
      {"touching-blocks",
       [&] {
         return mesh::MakeTouchingBlocks({-r, -r / 2, 0}, r);
       }},
      {"y-branch",
       [&] {
         return mesh::MakeYBranch({0, 0, 0}, size / 5);
       }},
      {"bow-tie",
       [&] {
         return mesh::MakeBowTie({-r, -r, 0}, r);
       }},
      {"sphere-with-holes",
       [&] {
         return mesh::MakeSphereWithHoles({0, 0, r}, r, facets, 3);
       }},
      {"demo-a", [&] { return mesh::MakeDemoPartA(segs); }},
      {"demo-b", [&] { return mesh::MakeDemoPartB(segs); }},
  };
  auto it = shapes.find(shape);
  if (it == shapes.end()) {
    std::string names;
    for (const auto& [name, make] : shapes) names += (names.empty() ? "" : ", ") + name;
    return Status::InvalidArgument("unknown shape '" + shape + "' (one of: " + names + ")");
  }
  return it->second();
}

}  // namespace

int RunGenerate(const std::vector<std::string>& argv) {
  Result<Args> args = Args::Parse(argv, kFlags);
  if (!args) {
    std::fprintf(stderr, "fdmctl generate: %s\n", args.error().message().c_str());
    return kExitUsage;
  }
  if (args->help()) {
    std::printf("%s%s", kHelp, FormatFlags(kFlags).c_str());
    return kExitOk;
  }
  auto fail = [](const Status& s) {
    std::fprintf(stderr, "fdmctl generate: %s\n", s.message().c_str());
    return ExitCodeFor(s);
  };
  if (args->positional().size() != 1) {
    return fail(Status::InvalidArgument("give exactly one SHAPE (see fdmctl generate --help)"));
  }
  auto out = args->Get("out");
  if (!out || out->empty()) return fail(Status::InvalidArgument("--out FILE is required"));
  Length size = Length::Mm(20);
  if (auto s = args->Get("size")) {
    Result<Length> parsed = ParseLength(*s);
    if (!parsed) return fail(parsed.error().WithContext("--size"));
    if (!(parsed->mm() > 0)) return fail(Status::InvalidArgument("--size must be positive"));
    size = *parsed;
  }
  Result<uint32_t> facets = ParseCount(*args, "facets", 5000);
  if (!facets) return fail(facets.error());
  Result<uint32_t> segments = ParseCount(*args, "segments", 64);
  if (!segments) return fail(segments.error());
  if (*segments < 3) return fail(Status::InvalidArgument("--segments must be at least 3"));
  mesh::StlWriteOptions write;
  write.format = args->Has("ascii") ? mesh::StlFormat::kAscii : mesh::StlFormat::kBinary;
  if (auto u = args->Get("units")) {
    Result<LengthUnit> unit = ParseLengthUnit(*u);
    if (!unit) return fail(unit.error().WithContext("--units"));
    write.units = *unit;
  }
  const std::string& shape = args->positional()[0];
  write.solid_name = shape;
  Result<Mesh> m = MakeShape(shape, size.mm(), *facets, *segments);
  if (!m) return fail(m.error());
  Status st = mesh::WriteStlFile(*out, *m, write);
  if (!st.ok()) return fail(st);
  std::fprintf(stderr, "wrote %s: %s, %zu facets, %s %s STL\n", out->c_str(), shape.c_str(),
               m->facets.size(), write.format == mesh::StlFormat::kAscii ? "ASCII" : "binary",
               std::string(LengthUnitSymbol(write.units)).c_str());
  return kExitOk;
}

}  // namespace fdm::cli
