// fdmctl generate: writes a procedurally generated test part as STL.
#include <fmt/format.h>

#include <cstdint>
#include <cstdlib>
#include <functional>
#include <map>

#include "args.h"
#include "commands.h"
#include "fdm/common/atomic_file.h"
#include "fdm/common/input_file.h"
#include "fdm/common/units.h"
#include "fdm/mesh/mesh_generators.h"
#include "fdm/mesh/stl_writer.h"

namespace fdm::cli {
namespace {

using mesh::Mesh;

// Bounds on what a user may ask for. A generated part is for trying the slicer and the tests:
// 20,000,000 facets is a 1 GB binary file (twenty times the benchmark sphere); sizes from 1 um to
// 1 km keep every coordinate, and every facet normal computed from them, a finite float that
// `fdmctl info` reads back.
constexpr uint64_t kMaxFacets = 20'000'000;
constexpr uint64_t kMaxSegments = 1'000'000;
constexpr Length kMinSize = Length::Mm(0.001);
constexpr Length kMaxSize = Length::Mm(1'000'000);

const std::vector<FlagSpec> kFlags = {
    {"out", true, "the STL file to write", "FILE", "", /*required=*/true},
    {"size", true, "overall size with its unit: diameter, or edge of a block", "LENGTH", "20mm"},
    {"facets", true, "about how many facets a sphere has", "N", "5000"},
    {"segments", true, "segments around round shapes other than spheres", "N", "64"},
    {"ascii", false, "write ASCII STL instead of binary", ""},
    {"units", true, "unit the file's numbers are written in: mm or in", "UNIT", "mm"},
};

std::string Help() {
  return fmt::format(
      "Writes a generated part with exact topology, for trying the slicer and for tests.\n"
      "Shapes: sphere, block, cylinder, cone (45 degrees), torus, hollow-box (a void inside),\n"
      "touching-blocks (two shells sharing a face), y-branch (one stem, two arms), bow-tie (two\n"
      "blocks sharing an edge), sphere-with-holes (three facets missing), and the thesis' demo\n"
      "parts demo-a (a 2 x 1 x 0.25 in plate with a hemisphere and a boss) and demo-b (the plate\n"
      "with a square pillar and a 45 degree cone), at their own size (--size does not apply).\n"
      "All shapes stand on z = 0 with their footprint centred on x = y = 0 where sensible.\n"
      "At most {} facets; sizes from {}mm to {}mm. The file is written atomically:\n"
      "complete under its name, or not at all.\n\n",
      kMaxFacets, kMinSize.mm(), kMaxSize.mm());
}

Result<uint64_t> ParseCount(const Args& args, const std::string& flag, uint64_t max) {
  const std::string v = args.Get(flag).value_or("");
  char* end = nullptr;
  const unsigned long long n = std::strtoull(v.c_str(), &end, 10);
  if (v.empty() || v[0] == '-' || *end != '\0' || n == 0 || n > max) {
    return Status::InvalidArgument(
        fmt::format("--{}: '{}' is not a whole number from 1 to {}", flag, v, max));
  }
  return static_cast<uint64_t>(n);
}

Result<Length> ParseSize(const Args& args) {
  const std::string text = args.Get("size").value_or("");
  Result<Length> size = ParseLength(text);
  if (!size) return size.error().WithContext("--size");
  if (!(size->mm() > 0)) return Status::InvalidArgument("--size must be positive");
  if (*size < kMinSize) {
    return Status::InvalidArgument(fmt::format(
        "--size: {} is less than the smallest generated size, {}mm", text, kMinSize.mm()));
  }
  if (*size > kMaxSize) {
    return Status::InvalidArgument(fmt::format(
        "--size: {} is more than the largest generated size, {}mm", text, kMaxSize.mm()));
  }
  return *size;
}

// A shape: how many facets it will have (known before it is built, so a request past the bound
// is refused without building it) and how to build it.
struct Shape {
  std::function<uint64_t()> facets;
  std::function<Mesh()> make;
};

Result<Mesh> MakeShape(const std::string& name, double size, uint32_t facets, uint32_t segs) {
  const double r = size / 2;
  const uint64_t ring = std::max<uint32_t>(8, segs / 2);
  auto fixed = [](uint64_t n) { return [n] { return n; }; };
  const std::map<std::string, Shape> shapes = {
      {"sphere",
       {[&] { return uint64_t{mesh::SphereFacetCount(facets)}; },
        [&] {
          return mesh::MakeSphere({0, 0, r}, r, facets);
        }}},
      {"block",
       {fixed(12),
        [&] {
          return mesh::MakeBlock({-r, -r, 0}, {r, r, size});
        }}},
      {"cylinder",
       {[&] { return uint64_t{4} * segs; },
        [&] {
          return mesh::MakeCylinder({0, 0, 0}, r, size, segs);
        }}},
      {"cone",
       {[&] { return uint64_t{2} * segs; },
        [&] {
          return mesh::MakeCone({0, 0, 0}, r, r, segs);
        }}},
      {"torus",
       {[&] { return uint64_t{2} * segs * ring; },
        [&] {
          return mesh::MakeTorus({0, 0, size / 8}, size * 3 / 8, size / 8, segs,
                                 static_cast<uint32_t>(ring));
        }}},
      {"hollow-box",
       {fixed(24),
        [&] {
          return mesh::MakeHollowBox({-r, -r, 0}, {r, r, size}, size / 5);
        }}},
      {"touching-blocks",
       {fixed(24),
        [&] {
          return mesh::MakeTouchingBlocks({-r, -r / 2, 0}, r);
        }}},
      {"y-branch",
       {fixed(32),
        [&] {
          return mesh::MakeYBranch({0, 0, 0}, size / 5);
        }}},
      {"bow-tie",
       {fixed(24),
        [&] {
          return mesh::MakeBowTie({-r, -r, 0}, r);
        }}},
      {"sphere-with-holes",
       {[&] { return uint64_t{mesh::SphereFacetCount(facets)}; },
        [&] {
          return mesh::MakeSphereWithHoles({0, 0, r}, r, facets, 3);
        }}},
      // The demo parts' hemisphere has about segments^2 / 2 facets: bounded from above.
      {"demo-a",
       {[&] { return uint64_t{segs} * segs + 64 * uint64_t{segs} + 64; },
        [&] { return mesh::MakeDemoPartA(segs); }}},
      {"demo-b",
       {[&] { return 64 * uint64_t{segs} + 64; }, [&] { return mesh::MakeDemoPartB(segs); }}},
  };
  auto it = shapes.find(name);
  if (it == shapes.end()) {
    std::string names;
    for (const auto& entry : shapes) names += (names.empty() ? "" : ", ") + entry.first;
    return Status::InvalidArgument("unknown shape '" + name + "' (one of: " + names + ")");
  }
  if (const uint64_t n = it->second.facets(); n > kMaxFacets) {
    return Status::InvalidArgument(
        fmt::format("a {} of {} segments has {} facets; at most {} are "
                    "generated (give fewer --segments)",
                    name, segs, n, kMaxFacets));
  }
  return it->second.make();
}

Status Generate(const Args& args) {
  if (args.positional().size() != 1) {
    return Status::InvalidArgument("give exactly one SHAPE (see fdmctl generate --help)");
  }
  const std::string out = *args.Get("out");
  if (out.empty()) return Status::InvalidArgument("--out FILE must not be empty");
  FDM_ASSIGN_OR_RETURN(const Length size, ParseSize(args));
  FDM_ASSIGN_OR_RETURN(const uint64_t facets, ParseCount(args, "facets", kMaxFacets));
  FDM_ASSIGN_OR_RETURN(const uint64_t segments, ParseCount(args, "segments", kMaxSegments));
  if (segments < 3) return Status::InvalidArgument("--segments must be at least 3");
  mesh::StlWriteOptions write;
  write.format = args.Has("ascii") ? mesh::StlFormat::kAscii : mesh::StlFormat::kBinary;
  Result<LengthUnit> unit = ParseLengthUnit(*args.Get("units"));
  if (!unit) return unit.error().WithContext("--units");
  write.units = *unit;
  const std::string& shape = args.positional()[0];
  write.solid_name = shape;
  FDM_ASSIGN_OR_RETURN(const Mesh m, MakeShape(shape, size.mm(), static_cast<uint32_t>(facets),
                                               static_cast<uint32_t>(segments)));
  const std::string bytes = mesh::StlBytes(m, write);
  if (bytes.size() > kMeshInputLimitBytes) {
    return Status::InvalidArgument(
        fmt::format("{}: the {} STL file would be {} bytes, more than the {} that fdmctl reads; "
                    "give fewer --facets{}",
                    out, write.format == mesh::StlFormat::kAscii ? "ASCII" : "binary", bytes.size(),
                    DescribeByteCount(kMeshInputLimitBytes),
                    write.format == mesh::StlFormat::kAscii ? " or leave out --ascii" : ""));
  }
  FDM_RETURN_IF_ERROR(WriteFileAtomically(out, bytes));
  fmt::print(stderr, "wrote {}: {}, {} facets, {} {} STL\n", out, shape, m.facets.size(),
             write.format == mesh::StlFormat::kAscii ? "ASCII" : "binary",
             LengthUnitSymbol(write.units));
  return Status::Ok();
}

}  // namespace

int RunGenerate(const std::vector<std::string>& argv) {
  return RunCommand("fdmctl generate", argv, kFlags,
                    FormatUsage("fdmctl generate SHAPE", kFlags) + "\n" + Help(), Generate);
}

}  // namespace fdm::cli
