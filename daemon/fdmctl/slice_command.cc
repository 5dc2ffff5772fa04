// fdmctl slice: slices a build of STL parts by uniform, conventional or local adaptive slicing,
// writes SSL, CLI, SVG layers and a side view, and prints what each method costs.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "args.h"
#include "commands.h"
#include "fdm/common/json_writer.h"
#include "fdm/common/units.h"
#include "fdm/slicer/build_layout.h"
#include "fdm/slicer/build_plan.h"
#include "fdm/slicer/plan_writers.h"
#include "fdm/slicer/slab_decomposition.h"

namespace fdm::cli {
namespace {

using slicer::BuildPlan;
using slicer::SlicingMethod;
using slicer::SlicingParameters;

const std::vector<FlagSpec> kFlags = {
    {"method", true, "local, conventional, uniform or all (default all)", "METHOD"},
    {"out", true, "directory for the SSL, CLI and SVG files (default: none written)", "DIR"},
    {"units", true, "unit of the numbers in the STL files: mm (default) or in", "UNIT"},
    {"place", true, "where the next part's lowest corner goes: X,Y[,Z] (once per part)", "XYZ"},
    {"gap", true, "gap between automatically placed parts (default 0.25in)", "LENGTH"},
    {"l-max", true, "thick slab height L_max (default 0.030in)", "LENGTH"},
    {"l-min", true, "thinnest layer L_min (default 0.005in)", "LENGTH"},
    {"c-max", true, "cusp height tolerance C_max (default 0.00354in)", "LENGTH"},
    {"thicknesses", true, "calibrated thin layers (default 0.005in,0.0075in,0.015in)", "LIST"},
    {"proximity", true, "contour matching: proximity tolerance (default 1.0in)", "LENGTH"},
    {"virtual-tolerance", true, "contour matching: virtual test tolerance (default 0in)", "LENGTH"},
    {"uniform-thickness", true, "layer thickness of the uniform method (default 0.005in)",
     "LENGTH"},
    {"section-y", true, "y of the side view's section plane (default: middle of the build)",
     "LENGTH"},
    {"repair", false, "close simple holes in the parts before slicing", ""},
    {"no-layer-svgs", false, "do not write one SVG per machine z step", ""},
    {"explain", false, "print every slab's contour pairs, the deciding tests and each alpha", ""},
    {"json", false, "print the results as one JSON document", ""},
};

constexpr const char* kHelp =
    "Usage: fdmctl slice PART.stl [PART.stl ...] [--method local|conventional|uniform|all]\n"
    "                    [--out DIR] [--explain] [--json] [OPTIONS]\n"
    "\n"
    "Slices the parts as one build. The build is cut into thick slabs L_max apart; in each slab\n"
    "the contours of its two planes are matched into sub-slabs (per part and feature), and each\n"
    "sub-slab gets alpha = ceil(L_max / C_max * max|n_z|) thin layers, rounded up to a calibrated\n"
    "thickness (local adaptive slicing). Conventional adaptive uses, per slab, the thinnest\n"
    "layer any of its sub-slabs needs; uniform uses one thickness everywhere.\n"
    "\n"
    "Prints, per method: machine z steps, layers deposited, area-passes (the sum over layers of\n"
    "their area: deposition work), perimeter length, and the worst predicted cusp (thickness x\n"
    "|n_z|), overall and where |n_z| <= C_max/L_min. With --out, writes <method>.ssl (inches),\n"
    "<method>.cli and <method>.bin.cli (mm), <method>.side.svg and <method>.layers/*.svg.\n"
    "Parts are placed in a row on the platform unless --place gives every part's offset.\n"
    "Every length needs its unit (0.030in, 0.76mm).\n"
    "\n";

int Fail(const Status& s) {
  std::fprintf(stderr, "fdmctl slice: %s\n", s.message().c_str());
  return ExitCodeFor(s);
}

Status LengthFlag(const Args& args, const std::string& flag, Length& out) {
  auto v = args.Get(flag);
  if (!v) return Status::Ok();
  Result<Length> l = ParseLength(*v);
  if (!l) return l.error().WithContext("--" + flag);
  out = *l;
  return Status::Ok();
}

std::vector<std::string> SplitCommas(const std::string& s) {
  std::vector<std::string> parts;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, ',')) parts.push_back(item);
  return parts;
}

Result<SlicingParameters> ParametersFrom(const Args& args) {
  SlicingParameters p;
  FDM_RETURN_IF_ERROR(LengthFlag(args, "l-max", p.l_max));
  FDM_RETURN_IF_ERROR(LengthFlag(args, "l-min", p.l_min));
  FDM_RETURN_IF_ERROR(LengthFlag(args, "c-max", p.c_max));
  FDM_RETURN_IF_ERROR(LengthFlag(args, "proximity", p.proximity));
  FDM_RETURN_IF_ERROR(LengthFlag(args, "virtual-tolerance", p.virtual_tolerance));
  FDM_RETURN_IF_ERROR(LengthFlag(args, "uniform-thickness", p.uniform_thickness));
  if (auto list = args.Get("thicknesses")) {
    p.thicknesses.clear();
    for (const std::string& item : SplitCommas(*list)) {
      Result<Length> l = ParseLength(item);
      if (!l) return l.error().WithContext("--thicknesses");
      p.thicknesses.push_back(*l);
    }
  }
  FDM_RETURN_IF_ERROR(slicer::Validate(p));
  return p;
}

Result<std::vector<mesh::Vec3>> Placements(const Args& args, size_t parts) {
  std::vector<mesh::Vec3> out;
  for (const std::string& place : args.GetAll("place")) {
    std::vector<std::string> xyz = SplitCommas(place);
    if (xyz.size() < 2 || xyz.size() > 3) {
      return Status::InvalidArgument("--place '" + place + "': give X,Y or X,Y,Z");
    }
    double v[3] = {0, 0, 0};
    for (size_t k = 0; k < xyz.size(); ++k) {
      Result<Length> l = ParseLength(xyz[k]);
      if (!l) return l.error().WithContext("--place");
      v[k] = l->mm();
    }
    out.push_back({v[0], v[1], v[2]});
  }
  if (!out.empty() && out.size() != parts) {
    return Status::InvalidArgument("--place was given " + std::to_string(out.size()) +
                                   " times for " + std::to_string(parts) +
                                   " parts: give it once per part, or not at all");
  }
  return out;
}

void PrintExplain(const slicer::SlabDecomposition& d) {
  const auto in = [](double mm) { return mm / kMillimetresPerInch; };
  for (size_t s = 0; s < d.slabs.size(); ++s) {
    const slicer::Slab& slab = d.slabs[s];
    std::printf("slab %zu: z %.5f .. %.5f in\n", s, in(slab.z_lo_mm), in(slab.z_hi_mm));
    auto list = [&](const char* plane, const std::vector<slicer::Contour>& cs,
                    const std::vector<int>& parent) {
      for (size_t i = 0; i < cs.size(); ++i) {
        std::printf("  %s %zu: %s%s, shell %u, %zu points, area %.5f in2, max|n_z| %.3f", plane, i,
                    cs[i].closed ? "" : "open ", cs[i].is_outer() ? "outer" : "hole", cs[i].shell,
                    cs[i].points.size(), cs[i].area_mm2 / (25.4 * 25.4), cs[i].max_abs_nz);
        if (parent[i] >= 0) std::printf(", inside %s %d", plane, parent[i]);
        std::printf("\n");
      }
    };
    list("lower", slab.lower, slab.lower_parent);
    list("upper", slab.upper, slab.upper_parent);
    for (const slicer::ContourPair& p : slab.pairs) {
      std::printf("  pair lower %u - upper %u: %s test, %s\n", p.lower, p.upper,
                  std::string(slicer::MatchTestName(p.decided_by)).c_str(),
                  std::string(slicer::MatchOutcomeName(p.outcome)).c_str());
    }
    for (size_t k = 0; k < slab.sub_slabs.size(); ++k) {
      const slicer::SubSlab& sub = slab.sub_slabs[k];
      std::printf("  sub-slab %zu: %s, lower {", k,
                  std::string(slicer::SubSlabKindName(sub.kind)).c_str());
      for (uint32_t i : sub.lower_contours) std::printf(" %u", i);
      std::printf(" } upper {");
      for (uint32_t j : sub.upper_contours) std::printf(" %u", j);
      std::printf(" }, %zu facets, max|n_z| %.4f, alpha %d (%.5f in), sliced %s%s\n",
                  sub.facets.size(), sub.max_abs_nz, sub.alpha, d.params.l_max.in() / sub.alpha,
                  std::string(slicer::SliceDirectionName(sub.direction)).c_str(),
                  sub.probable ? ", probable" : "");
    }
  }
}

void WriteSummaryJson(JsonWriter& json, const BuildPlan& plan) {
  const auto& s = plan.summary;
  json.BeginObject();
  json.Member("method", slicer::SlicingMethodName(plan.method));
  json.Member("machine_steps", s.machine_steps);
  json.Member("layers", s.layers);
  json.Member("regions", static_cast<uint64_t>(plan.regions.size()));
  json.Member("area_passes_mm2", s.area_passes_mm2);
  json.Member("perimeter_mm", s.perimeter_mm);
  json.Member("worst_cusp_mm", s.worst_cusp_mm);
  json.Member("worst_cusp_reachable_mm", s.worst_cusp_reachable_mm);
  json.Key("regions_detail").BeginArray();
  for (const slicer::Region& r : plan.regions) {
    json.BeginObject();
    json.Member("id", r.id).Member("part", r.part).Member("slab", r.slab);
    json.Member("z_lo_mm", r.z_lo_mm).Member("z_hi_mm", r.z_hi_mm);
    json.Member("alpha", r.alpha).Member("thickness_mm", r.thickness_mm);
    json.Member("max_abs_nz", r.max_abs_nz);
    json.Member("kind", slicer::SubSlabKindName(r.kind));
    json.Member("layers", static_cast<uint64_t>(r.layers.size()));
    json.Key("formed_by").BeginArray();
    for (slicer::MatchTest t : r.formed_by) json.String(slicer::MatchTestName(t));
    json.EndArray();
    json.EndObject();
  }
  json.EndArray();
  json.EndObject();
}

}  // namespace

int RunSlice(const std::vector<std::string>& argv) {
  Result<Args> args = Args::Parse(argv, kFlags);
  if (!args) return Fail(args.error());
  if (args->help()) {
    std::printf("%s%s", kHelp, FormatFlags(kFlags).c_str());
    return kExitOk;
  }
  const auto& files = args->positional();
  if (files.empty()) return Fail(Status::InvalidArgument("no STL file given (see --help)"));
  Result<SlicingParameters> params = ParametersFrom(*args);
  if (!params) return Fail(params.error());
  std::vector<SlicingMethod> methods;
  const std::string method_name = args->Get("method").value_or("all");
  if (method_name == "all") {
    methods = {SlicingMethod::kUniform, SlicingMethod::kConventional, SlicingMethod::kLocal};
  } else {
    Result<SlicingMethod> m = slicer::ParseSlicingMethod(method_name);
    if (!m) return Fail(m.error().WithContext("--method"));
    methods = {*m};
  }
  mesh::MeshLoadOptions load;
  if (auto u = args->Get("units")) {
    Result<LengthUnit> unit = ParseLengthUnit(*u);
    if (!unit) return Fail(unit.error().WithContext("--units"));
    load.stl.units = *unit;
  }
  load.repair = args->Has("repair");
  slicer::LayoutOptions layout;
  if (Status st = LengthFlag(*args, "gap", layout.gap); !st.ok()) return Fail(st);
  Result<std::vector<mesh::Vec3>> places = Placements(*args, files.size());
  if (!places) return Fail(places.error());
  const bool json = args->Has("json");

  std::vector<slicer::PartPlacement> parts;
  for (size_t i = 0; i < files.size(); ++i) {
    Result<mesh::PreparedMesh> part = mesh::LoadMesh(files[i], load);
    if (!part) return Fail(part.error());
    if (!part->watertight() && !part->mesh.facets.empty()) {
      std::fprintf(stderr, "fdmctl slice: warning: %s is not watertight (%llu open edges)%s\n",
                   files[i].c_str(), static_cast<unsigned long long>(part->report.open_edges),
                   load.repair ? "" : "; --repair closes simple holes");
    }
    slicer::PartPlacement p{files[i], std::move(*part), std::nullopt};
    if (!places->empty()) p.corner_mm = (*places)[i];
    parts.push_back(std::move(p));
  }
  Result<slicer::Build> build = slicer::LayOutBuild(std::move(parts), layout);
  if (!build) return Fail(build.error());
  Result<slicer::SlabDecomposition> slabs = slicer::DecomposeIntoSlabs(build->mesh, *params);
  if (!slabs) return Fail(slabs.error());
  if (args->Has("explain")) PrintExplain(*slabs);

  const mesh::Box3 box = mesh::Bounds(build->mesh.mesh);
  double section_y = 0.5 * (box.min.y + box.max.y);
  if (args->Get("section-y")) {
    Length y;
    if (Status st = LengthFlag(*args, "section-y", y); !st.ok()) return Fail(st);
    section_y = y.mm();
  }
  const auto out_dir = args->Get("out");
  std::vector<BuildPlan> plans;
  for (SlicingMethod m : methods) {
    Result<BuildPlan> plan = slicer::PlanLayers(build->mesh, *slabs, m, build->shell_part);
    if (!plan) return Fail(plan.error());
    if (out_dir) {
      Status st = slicer::WritePlanFiles(*plan, *out_dir, std::string(slicer::SlicingMethodName(m)),
                                         section_y, !args->Has("no-layer-svgs"));
      if (!st.ok()) return Fail(st);
    }
    plans.push_back(std::move(*plan));
  }

  const mesh::Vec3 size = box.size();
  if (json) {
    JsonWriter out;
    out.BeginObject();
    out.Key("parts").BeginArray();
    for (const slicer::PlacedPart& p : build->parts) {
      out.BeginObject().Member("name", p.name);
      out.Key("offset_mm").BeginArray().Number(p.offset_mm.x).Number(p.offset_mm.y);
      out.Number(p.offset_mm.z).EndArray().EndObject();
    }
    out.EndArray();
    out.Member("slabs", static_cast<uint64_t>(slabs->slabs.size()));
    out.Member("l_max_mm", params->l_max.mm());
    out.Key("methods").BeginArray();
    for (const BuildPlan& plan : plans) WriteSummaryJson(out, plan);
    out.EndArray().EndObject();
    std::printf("%s\n", out.str().c_str());
    return kExitOk;
  }
  std::printf("build: %zu part%s, %.4f x %.4f x %.4f in, %zu slabs of %.4f in\n",
              build->parts.size(), build->parts.size() == 1 ? "" : "s", size.x / 25.4,
              size.y / 25.4, size.z / 25.4, slabs->slabs.size(), params->l_max.in());
  std::printf("%-13s %8s %8s %8s %14s %13s %12s %12s\n", "method", "z steps", "layers", "regions",
              "area-passes", "perimeter", "worst cusp", "(reachable)");
  std::printf("%-13s %8s %8s %8s %14s %13s %12s %12s\n", "", "", "", "", "in2", "in", "in", "in");
  for (const BuildPlan& plan : plans) {
    const auto& s = plan.summary;
    std::printf("%-13s %8llu %8llu %8zu %14.3f %13.2f %12.5f %12.5f\n",
                std::string(slicer::SlicingMethodName(plan.method)).c_str(),
                static_cast<unsigned long long>(s.machine_steps),
                static_cast<unsigned long long>(s.layers), plan.regions.size(),
                s.area_passes_mm2 / (25.4 * 25.4), s.perimeter_mm / 25.4, s.worst_cusp_mm / 25.4,
                s.worst_cusp_reachable_mm / 25.4);
  }
  if (plans.size() == 3) {
    const double u = plans[0].summary.area_passes_mm2, c = plans[1].summary.area_passes_mm2,
                 l = plans[2].summary.area_passes_mm2;
    std::printf(
        "local adaptive deposits %.1f%% less area than conventional and %.1f%% less "
        "than uniform\n",
        100.0 * (c - l) / c, 100.0 * (u - l) / u);
  }
  if (slabs->open_contours > 0) {
    std::printf("warning: %llu open contours (the mesh has holes)\n",
                static_cast<unsigned long long>(slabs->open_contours));
  }
  if (out_dir) std::printf("files written to %s\n", out_dir->c_str());
  return kExitOk;
}

}  // namespace fdm::cli
