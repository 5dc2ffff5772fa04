// fdmctl slice: slices a build of STL parts by uniform, conventional, local adaptive or
// local-split slicing
// (the pipeline's job, stopped after slicing), writes SSL, CLI, SVG layers and a side view, and
// prints what each method costs.
#include <fmt/format.h>

#include <optional>

#include "args.h"
#include "commands.h"
#include "fdm/common/json_writer.h"
#include "fdm/common/units.h"
#include "fdm/pipeline/pipeline.h"
#include "fdm/slicer/plan_writers.h"
#include "job_flags.h"
#include "job_run.h"
#include "output_folder.h"

namespace fdm::cli {
namespace {

using slicer::BuildPlan;
using slicer::SlicingParameters;

// The build job's flags (job_flags.h), with slice's own.
std::vector<FlagSpec> Flags() {
  std::vector<FlagSpec> f = BuildJobFlags(
      {"out", true, "folder for the SSL, CLI and SVG files, replaced whole (default: none)",
       "DIR"});
  const std::vector<FlagSpec> own = {
      {"no-layer-svgs", false, "do not write one SVG per machine z step", ""},
      {"explain", false, "print every slab's contour pairs, the deciding tests and each alpha", ""},
      {"json", false, "print the results as one JSON document", ""},
      {"quiet", false, "no progress line on stderr", ""},
  };
  f.insert(f.end(), own.begin(), own.end());
  return f;
}

constexpr const char* kHelp =
    "Slices the parts as one build. The build is cut into thick slabs L_max apart, and also at\n"
    "every flat face and the build's top, so parts end at their drawn heights; in each slab the\n"
    "contours of its two planes are matched into sub-slabs (per part and feature), and each\n"
    "sub-slab gets alpha = ceil(L_max / C_max * max|n_z|) thin layers, rounded up to a calibrated\n"
    "thickness (local adaptive slicing); a slab cut short by a flat face gets the stack of\n"
    "calibrated layers that ends on it, or nearest it. Conventional adaptive uses, per slab, the\n"
    "thinnest layer any of its sub-slabs needs; uniform uses one thickness everywhere.\n"
    "Local-split lays each region as local does but only an exterior band (--split-band) at its\n"
    "thickness: the interior every thin layer of a thicker calibrated layer shares is laid once\n"
    "at that thickness (docs/METHOD.md, section 9).\n"
    "The shells of one file are one solid (overlapping shells are laid once); parts placed into\n"
    "each other are refused unless --allow-overlap, and a part placed above the platform is\n"
    "refused.\n"
    "\n"
    "Prints, per method: machine z steps, layers deposited, area-passes (the sum over layers of\n"
    "their area: deposition work), perimeter length, and the worst predicted cusp (thickness x\n"
    "|n_z|), overall and where |n_z| <= C_max/L_min; then per part its mesh volume and height\n"
    "against what its layers deposit and how tall they build it. With --out, writes\n"
    "<method>.ssl (inches), "
    "<method>.cli and <method>.bin.cli (mm), <method>.side.svg and <method>.layers/*.svg.\n"
    "The --out folder is written whole or not at all: the files go into a temporary folder\n"
    "beside it, which replaces it only when every file is written, so no file of an earlier run\n"
    "is left and a failed run leaves the earlier output as it was. It must be a new or empty\n"
    "folder, or one that an earlier run wrote.\n"
    "Parts are placed in a row on the platform unless --place gives every part's offset.\n"
    "Every length needs its unit (0.030in, 0.76mm).\n"
    "\n";

// Lengths in inches, areas in square inches: the units of the thesis' tables.
double In(double mm) { return mm / kMillimetresPerInch; }
double In2(double mm2) { return mm2 / (kMillimetresPerInch * kMillimetresPerInch); }

// "{ 0 2 }", "{ }".
std::string IndexSet(const std::vector<uint32_t>& indices) {
  std::string out = "{";
  for (uint32_t i : indices) fmt::format_to(std::back_inserter(out), " {}", i);
  return out + " }";
}

void PrintExplain(const slicer::SlabDecomposition& d) {
  for (size_t s = 0; s < d.slabs.size(); ++s) {
    const slicer::Slab& slab = d.slabs[s];
    fmt::print("slab {}: z {:.5f} .. {:.5f} in\n", s, In(slab.z_lo_mm), In(slab.z_hi_mm));
    auto list = [&](const char* plane, const std::vector<slicer::Contour>& cs,
                    const std::vector<int>& parent) {
      for (size_t i = 0; i < cs.size(); ++i) {
        fmt::print("  {} {}: {}{}, shell {}, {} points, area {:.5f} in2, max|n_z| {:.3f}", plane, i,
                   cs[i].closed ? "" : "open ", cs[i].is_outer() ? "outer" : "hole", cs[i].shell,
                   cs[i].points.size(), In2(cs[i].area_mm2), cs[i].max_abs_nz);
        if (parent[i] >= 0) fmt::print(", inside {} {}", plane, parent[i]);
        fmt::print("\n");
      }
    };
    list("lower", slab.lower, slab.lower_parent);
    list("upper", slab.upper, slab.upper_parent);
    for (const slicer::ContourPair& p : slab.pairs) {
      fmt::print("  pair lower {} - upper {}: {} test, {}\n", p.lower, p.upper,
                 slicer::MatchTestName(p.decided_by), slicer::MatchOutcomeName(p.outcome));
    }
    for (size_t k = 0; k < slab.sub_slabs.size(); ++k) {
      const slicer::SubSlab& sub = slab.sub_slabs[k];
      fmt::print(
          "  sub-slab {}: {}, lower {} upper {}, {} facets, max|n_z| {:.4f}, alpha {} "
          "({:.5f} in), sliced {}{}\n",
          k, slicer::SubSlabKindName(sub.kind), IndexSet(sub.lower_contours),
          IndexSet(sub.upper_contours), sub.facets.size(), sub.max_abs_nz, sub.alpha,
          d.params.l_max.in() / sub.alpha, slicer::SliceDirectionName(sub.direction),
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
  json.Key("parts").BeginArray();
  for (const slicer::PartSummary& p : s.parts) {
    json.BeginObject();
    json.Member("part", p.part);
    json.Member("mesh_volume_mm3", p.mesh_volume_mm3);
    json.Member("deposited_volume_mm3", p.deposited_volume_mm3);
    json.Member("mesh_height_mm", p.mesh_z_max_mm - p.mesh_z_min_mm);
    json.Member("built_height_mm", p.built_top_mm - p.mesh_z_min_mm);
    json.EndObject();
  }
  json.EndArray();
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

// The name of a part of the plan (parts united by --allow-overlap are listed by the first).
std::string PartName(const slicer::Build& build, uint32_t part) {
  return part < build.parts.size() ? build.parts[part].name : fmt::format("part {}", part);
}

// Per part and method: what it was drawn as against what its layers deposit.
void PrintParts(const pipeline::JobResult& result) {
  fmt::print("\n{:<13} {:<24} {:>12} {:>12} {:>8} {:>10} {:>10}\n", "method", "part", "mesh volume",
             "deposited", "error", "height", "built");
  fmt::print("{:<13} {:<24} {:>12} {:>12} {:>8} {:>10} {:>10}\n", "", "", "in3", "in3", "%", "in",
             "in");
  constexpr double kIn3 = kMillimetresPerInch * kMillimetresPerInch * kMillimetresPerInch;
  for (const pipeline::MethodResult& m : result.methods) {
    const BuildPlan& plan = m.plan;
    for (const slicer::PartSummary& p : plan.summary.parts) {
      if (p.mesh_volume_mm3 == 0.0 && p.deposited_volume_mm3 == 0.0) continue;  // united away
      std::string name = PartName(result.build, p.part);
      if (name.size() > 24) name = "..." + name.substr(name.size() - 21);
      const double error = p.mesh_volume_mm3 != 0.0
                               ? 100.0 * (p.deposited_volume_mm3 / p.mesh_volume_mm3 - 1.0)
                               : 0.0;
      fmt::print("{:<13} {:<24} {:>12.5f} {:>12.5f} {:>+8.2f} {:>10.5f} {:>10.5f}\n",
                 slicer::SlicingMethodName(plan.method), name, p.mesh_volume_mm3 / kIn3,
                 p.deposited_volume_mm3 / kIn3, error, In(p.mesh_z_max_mm - p.mesh_z_min_mm),
                 In(p.built_top_mm - p.mesh_z_min_mm));
    }
  }
}

void PrintSummary(const pipeline::JobResult& result) {
  const slicer::Build& build = result.build;
  const slicer::SlabDecomposition& slabs = result.slabs;
  const SlicingParameters& params = slabs.params;
  const mesh::Vec3 size = mesh::Bounds(build.mesh.mesh).size();
  fmt::print("build: {} part{}, {:.4f} x {:.4f} x {:.4f} in, {} slabs of {:.4f} in\n",
             build.parts.size(), build.parts.size() == 1 ? "" : "s", In(size.x), In(size.y),
             In(size.z), slabs.slabs.size(), params.l_max.in());
  fmt::print("{:<13} {:>8} {:>8} {:>8} {:>14} {:>13} {:>12} {:>12}\n", "method", "z steps",
             "layers", "regions", "area-passes", "perimeter", "worst cusp", "(reachable)");
  fmt::print("{:<13} {:>8} {:>8} {:>8} {:>14} {:>13} {:>12} {:>12}\n", "", "", "", "", "in2", "in",
             "in", "in");
  for (const pipeline::MethodResult& m : result.methods) {
    const BuildPlan& plan = m.plan;
    const auto& s = plan.summary;
    fmt::print("{:<13} {:>8} {:>8} {:>8} {:>14.3f} {:>13.2f} {:>12.5f} {:>12.5f}\n",
               slicer::SlicingMethodName(plan.method), s.machine_steps, s.layers,
               plan.regions.size(), In2(s.area_passes_mm2), In(s.perimeter_mm), In(s.worst_cusp_mm),
               In(s.worst_cusp_reachable_mm));
  }
  auto area_of = [&](slicer::SlicingMethod method) -> std::optional<double> {
    for (const pipeline::MethodResult& m : result.methods) {
      if (m.plan.method == method) return m.plan.summary.area_passes_mm2;
    }
    return std::nullopt;
  };
  const std::optional<double> u = area_of(slicer::SlicingMethod::kUniform),
                              c = area_of(slicer::SlicingMethod::kConventional),
                              l = area_of(slicer::SlicingMethod::kLocal),
                              ls = area_of(slicer::SlicingMethod::kLocalSplit);
  if (u && c && l) {
    fmt::print(
        "local adaptive deposits {:.1f}% less area than conventional and {:.1f}% less than "
        "uniform\n",
        100.0 * (*c - *l) / *c, 100.0 * (*u - *l) / *u);
    if (ls) {
      fmt::print(
          "local-split deposits {:.1f}% less area than conventional, {:.1f}% less than uniform "
          "and {:.1f}% less than local\n",
          100.0 * (*c - *ls) / *c, 100.0 * (*u - *ls) / *u, 100.0 * (*l - *ls) / *l);
    }
  }
  PrintParts(result);
  if (slabs.open_contours > 0) {
    fmt::print("warning: {} open contours (the mesh has holes)\n", slabs.open_contours);
  }
}

void PrintJson(const pipeline::JobResult& result) {
  const slicer::SlabDecomposition& slabs = result.slabs;
  JsonWriter out;
  out.BeginObject();
  out.Key("parts").BeginArray();
  for (const slicer::PlacedPart& p : result.build.parts) {
    out.BeginObject().Member("name", p.name);
    out.Key("offset_mm").BeginArray().Number(p.offset_mm.x).Number(p.offset_mm.y);
    out.Number(p.offset_mm.z).EndArray().EndObject();
  }
  out.EndArray();
  out.Member("slabs", static_cast<uint64_t>(slabs.slabs.size()));
  out.Member("l_max_mm", slabs.params.l_max.mm());
  out.Key("methods").BeginArray();
  for (const pipeline::MethodResult& m : result.methods) WriteSummaryJson(out, m.plan);
  out.EndArray().EndObject();
  fmt::print("{}\n", out.str());
}

Status Slice(const Args& args) {
  FDM_ASSIGN_OR_RETURN(pipeline::Job job, JobFrom(args));
  job.roads = false;
  FDM_ASSIGN_OR_RETURN(const std::optional<double> section_y, SectionYMm(args));
  // The output folder is checked before the slicing, which may take long.
  std::optional<OutputFolder> out;
  if (auto dir = args.Get("out")) {
    FDM_ASSIGN_OR_RETURN(OutputFolder folder, OutputFolder::Begin(*dir));
    out.emplace(std::move(folder));
  }

  // Ctrl-C cancels the job and its writing, not what is printed after.
  std::optional<JobRun> run;
  run.emplace("fdmctl slice", args.Has("quiet"));
  const pipeline::RunControl& control = run->control();
  FDM_ASSIGN_OR_RETURN(const pipeline::JobResult result, pipeline::RunJob(job, control));
  if (args.Has("explain")) PrintExplain(result.slabs);
  if (out) {
    const mesh::Box3 box = mesh::Bounds(result.build.mesh.mesh);
    const double y = section_y.value_or(0.5 * (box.min.y + box.max.y));
    for (const pipeline::MethodResult& m : result.methods) {
      const std::string stem(slicer::SlicingMethodName(m.plan.method));
      if (control.cancelled()) return Status::Cancelled("the job was cancelled while writing");
      FDM_RETURN_IF_ERROR(
          slicer::WritePlanFiles(m.plan, out->path(), stem, y, !args.Has("no-layer-svgs")));
      control.Report("write " + stem, 1.0);
    }
    if (control.cancelled()) return Status::Cancelled("the job was cancelled while writing");
    FDM_RETURN_IF_ERROR(out->Commit());
  }
  run.reset();

  if (args.Has("json")) {
    PrintJson(result);
  } else {
    PrintSummary(result);
    if (out) fmt::print("files written to {}\n", out->destination());
  }
  return Status::Ok();
}

}  // namespace

int RunSlice(const std::vector<std::string>& argv) {
  const std::vector<FlagSpec> flags = Flags();
  return RunCommand("fdmctl slice", argv, flags,
                    FormatUsage("fdmctl slice PART.stl [PART.stl ...]", flags) + "\n" + kHelp,
                    Slice);
}

}  // namespace fdm::cli
