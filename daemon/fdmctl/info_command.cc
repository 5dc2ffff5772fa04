// fdmctl info: reads STL parts and prints their mesh report.
#include <fmt/format.h>

#include <cstdint>
#include <cstdlib>

#include "args.h"
#include "commands.h"
#include "fdm/common/json_writer.h"
#include "fdm/common/units.h"
#include "fdm/mesh/mesh_loader.h"
#include "fdm/mesh/mesh_report.h"

namespace fdm::cli {
namespace {

const std::vector<FlagSpec> kFlags = {
    {"units", true, "unit of the numbers in the files: mm, cm, m or in", "UNIT", "mm"},
    {"scale", true, "multiply every coordinate by FACTOR after the unit", "FACTOR", "1"},
    {"weld-tolerance", true, "also merge vertices closer than this length", "LENGTH", "0mm"},
    {"repair", false, "close simple holes (loops of open edges) and report what was closed", ""},
    {"max-hole-edges", true, "with --repair, leave holes with more edges than N open", "N"},
    {"json", false, "print one JSON document instead of text", ""},
};

constexpr const char* kHelp =
    "Reads each STL file (ASCII or binary), welds its vertices, rebuilds its topology and\n"
    "orients its shells, then reports: facets and vertices, open and non-manifold edges, facets\n"
    "flipped, and for every shell (connected piece) whether it is closed, a part or a void,\n"
    "its area, volume and bounds. Lengths are reported in the --units of the input.\n"
    "A file may be a pipe or a device; files of more than 4 GiB are refused.\n"
    "Exit code 0 when every file was read (even with holes), 65 when one is malformed, 66 when\n"
    "one is missing or unreadable, 64 for a wrong option.\n"
    "\n";

Result<mesh::MeshLoadOptions> LoadOptions(const Args& args) {
  mesh::MeshLoadOptions options;
  Result<LengthUnit> unit = ParseLengthUnit(*args.Get("units"));
  if (!unit) return unit.error().WithContext("--units");
  options.stl.units = *unit;
  FDM_ASSIGN_OR_RETURN(options.stl.scale, ParseFactor("scale", *args.Get("scale")));
  Result<Length> tol = ParseLength(*args.Get("weld-tolerance"));
  if (!tol) return tol.error().WithContext("--weld-tolerance");
  if (tol->mm() < 0) return Status::InvalidArgument("--weld-tolerance: must not be negative");
  options.weld.tolerance_mm = tol->mm();
  options.repair = args.Has("repair");
  if (auto m = args.Get("max-hole-edges")) {
    char* end = nullptr;
    const unsigned long long n = std::strtoull(m->c_str(), &end, 10);
    if (m->empty() || (*m)[0] == '-' || *end != '\0' || n > UINT32_MAX) {
      return Status::InvalidArgument(
          fmt::format("--max-hole-edges: '{}' is not a whole number from 0 to {}", *m, UINT32_MAX));
    }
    options.holes.max_edges = static_cast<uint32_t>(n);
  }
  return options;
}

}  // namespace

int RunInfo(const std::vector<std::string>& argv) {
  Result<Args> args = Args::Parse(argv, kFlags);
  if (args && args->help()) {
    fmt::print("{}\n{}{}", FormatUsage("fdmctl info PART.stl [PART.stl ...]", kFlags), kHelp,
               FormatFlags(kFlags));
    return kExitOk;
  }
  Result<mesh::MeshLoadOptions> options = args ? LoadOptions(*args) : args.error();
  if (options && args->positional().empty()) {
    options = Status::InvalidArgument("no STL file given (see fdmctl info --help)");
  }
  if (!options) {
    fmt::print(stderr, "fdmctl info: {}\n", options.error().message());
    return ExitCodeFor(options.error());
  }
  const bool json = args->Has("json");
  int exit_code = kExitOk;
  JsonWriter out;
  if (json) out.BeginObject().Key("parts").BeginArray();
  for (const std::string& path : args->positional()) {
    Result<mesh::PreparedMesh> part = mesh::LoadMesh(path, *options);
    if (!part) {
      fmt::print(stderr, "fdmctl info: {}\n", part.error().message());
      if (exit_code == kExitOk) exit_code = ExitCodeFor(part.error());
      if (json) {
        out.BeginObject().Member("source", path).Member("error", part.error().message());
        out.EndObject();
      }
      continue;
    }
    if (json) {
      mesh::WriteMeshReportJson(*part, out);
    } else {
      fmt::print("{}", mesh::FormatMeshReport(*part, options->stl.units));
    }
  }
  if (json) {
    out.EndArray().EndObject();
    fmt::print("{}\n", out.str());
  }
  return exit_code;
}

}  // namespace fdm::cli
