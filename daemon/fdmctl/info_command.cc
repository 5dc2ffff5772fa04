// fdmctl info: reads STL parts and prints their mesh report.
#include <cstdint>
#include <cstdio>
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
    {"units", true, "unit of the numbers in the files: mm (default) or in", "UNIT"},
    {"weld-tolerance", true, "also merge vertices closer than this, e.g. 0.001mm (default 0)",
     "LENGTH"},
    {"repair", false, "close simple holes (loops of open edges) and report what was closed", ""},
    {"max-hole-edges", true, "with --repair, leave holes with more edges than N open", "N"},
    {"json", false, "print one JSON document instead of text", ""},
};

constexpr const char* kHelp =
    "Usage: fdmctl info PART.stl [PART.stl ...] [OPTIONS]\n"
    "\n"
    "Reads each STL file (ASCII or binary), welds its vertices, rebuilds its topology and\n"
    "orients its shells, then reports: facets and vertices, open and non-manifold edges, facets\n"
    "flipped, and for every shell (connected piece) whether it is closed, a part or a void,\n"
    "its area, volume and bounds. Lengths are reported in the --units of the input.\n"
    "Exit code 0 when every file was read (even with holes), 65 when one is malformed, 66 when\n"
    "one is missing.\n"
    "\n";

}  // namespace

int RunInfo(const std::vector<std::string>& argv) {
  Result<Args> args = Args::Parse(argv, kFlags);
  if (!args) {
    std::fprintf(stderr, "fdmctl info: %s\n", args.error().message().c_str());
    return kExitUsage;
  }
  if (args->help()) {
    std::printf("%s%s", kHelp, FormatFlags(kFlags).c_str());
    return kExitOk;
  }
  if (args->positional().empty()) {
    std::fprintf(stderr, "fdmctl info: no STL file given (see fdmctl info --help)\n");
    return kExitUsage;
  }
  mesh::MeshLoadOptions options;
  if (auto u = args->Get("units")) {
    Result<LengthUnit> unit = ParseLengthUnit(*u);
    if (!unit) {
      std::fprintf(stderr, "fdmctl info: --units: %s\n", unit.error().message().c_str());
      return kExitUsage;
    }
    options.stl.units = *unit;
  }
  if (auto t = args->Get("weld-tolerance")) {
    Result<Length> tol = ParseLength(*t);
    if (!tol || tol->mm() < 0) {
      std::fprintf(stderr, "fdmctl info: --weld-tolerance: %s\n",
                   tol ? "must not be negative" : tol.error().message().c_str());
      return kExitUsage;
    }
    options.weld.tolerance_mm = tol->mm();
  }
  options.repair = args->Has("repair");
  if (auto m = args->Get("max-hole-edges")) {
    char* end = nullptr;
    unsigned long n = std::strtoul(m->c_str(), &end, 10);
    if (m->empty() || *end != '\0' || n > UINT32_MAX) {
      std::fprintf(stderr, "fdmctl info: --max-hole-edges: '%s' is not a whole number\n",
                   m->c_str());
      return kExitUsage;
    }
    options.holes.max_edges = static_cast<uint32_t>(n);
  }
  const bool json = args->Has("json");

  int exit_code = kExitOk;
  JsonWriter out;
  if (json) out.BeginObject().Key("parts").BeginArray();
  for (const std::string& path : args->positional()) {
    Result<mesh::PreparedMesh> part = mesh::LoadMesh(path, options);
    if (!part) {
      std::fprintf(stderr, "fdmctl info: %s\n", part.error().message().c_str());
      const int code = ExitCodeFor(part.error());
      if (exit_code == kExitOk) exit_code = code;
      if (json) {
        out.BeginObject().Member("source", path).Member("error", part.error().message());
        out.EndObject();
      }
      continue;
    }
    if (json) {
      mesh::WriteMeshReportJson(*part, out);
    } else {
      std::fputs(mesh::FormatMeshReport(*part, options.stl.units).c_str(), stdout);
    }
  }
  if (json) {
    out.EndArray().EndObject();
    std::printf("%s\n", out.str().c_str());
  }
  return exit_code;
}

}  // namespace fdm::cli
