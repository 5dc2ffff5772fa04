// fdmctl plan: the whole job through the pipeline library: parts to programs, G-code, pictures
// and the table of what each slicing method costs.
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include <fmt/format.h>

#include "args.h"
#include "commands.h"
#include "fdm/common/json_writer.h"
#include "job_flags.h"
#include "job_run.h"
#include "output_folder.h"

#if FDM_PIPELINE_CALIBDB
#include "fdm/calibdb/defaults.h"
#include "fdm/pipeline/calibdb_profile.h"
#include "fdm/pipeline/job_output.h"
#include "fdm/pipeline/pipeline.h"
#include "fdm/pipeline/report.h"
#endif

namespace fdm::cli {
namespace {

constexpr const char* kHelp =
    "Usage: fdmctl plan PART.stl [PART.stl ...] --out DIR [--method "
    "local|local-split|conventional|uniform|all]\n"
    "                   [--profile P] [--db FILE] [--gcode] [--json] [OPTIONS]\n"
    "\n"
    "Plans the build of the parts for a machine: slices them by each method (as fdmctl slice\n"
    "does), turns every region's layers into roads (perimeters, then contour or raster fill, and\n"
    "narrower calibrated roads in gaps) with the flow the calibrated table gives for the\n"
    "region's thickness, orders them for short travel, and writes per method the machine program\n"
    "(<method>.fdmprog, docs/PROGRAM.md), with --gcode Marlin G-code (<method>.gcode), pictures\n"
    "(<method>.roads/NNNNN.svg per z step, <method>.side.svg) and the build-time estimate per z\n"
    "step (<method>.steps.csv); report.txt and report.json hold the table it prints: z steps,\n"
    "roads, deposition and travel length, material volume, estimated build time, area-passes;\n"
    "with every method, each as a percentage of uniform and the points local and local-split\n"
    "save (a local-split interior is laid at the z step where its thick layer ends).\n"
    "The output folder is written whole or not at all, and must be new, empty, or one that an\n"
    "earlier run wrote.\n"
    "\n"
    "The profile and its flow curves come from the calibration database (--db FILE, else\n"
    "$FDM_CALIB_DB, else ./fdm-calib.sqlite); when there is none, the built-in defaults a new\n"
    "database starts with are used, and the output says so. Every length needs its unit.\n"
    "\n";

std::vector<FlagSpec> Flags() {
  std::vector<FlagSpec> f = BuildJobFlags({"out", true, "the output folder (required)", "DIR"});
  const std::vector<FlagSpec> own = {
      {"profile", true, "the calibration profile (default p400-t12-270-70-raster)", "P"},
      {"db", true, "the calibration database (default $FDM_CALIB_DB, else ./fdm-calib.sqlite)",
       "FILE"},
      {"gcode", false, "also write Marlin G-code", ""},
      {"json", false, "print the report as one JSON document", ""},
      {"road-width", true, "the standard road width (default 0.020in)", "LENGTH"},
      {"perimeters", true, "perimeter roads per layer, 1 to 20 (default 1)", "N"},
      {"fill", true, "contour or raster (default: the profile's build style)", "STYLE"},
      {"threads", true, "worker threads for the roads (default: one per core, at most 8)", "N"},
      {"steps", false, "print the estimated time of every z step", ""},
      {"no-layer-svgs", false, "do not write a picture of every z step's roads", ""},
      {"quiet", false, "no progress line on stderr", ""},
  };
  f.insert(f.end(), own.begin(), own.end());
  return f;
}

#if FDM_PIPELINE_CALIBDB

Result<int> IntFlag(const Args& args, const std::string& flag, int lo, int hi, int fallback) {
  auto v = args.Get(flag);
  if (!v) return fallback;
  char* end = nullptr;
  const long n = std::strtol(v->c_str(), &end, 10);
  if (v->empty() || *end != '\0' || n < lo || n > hi) {
    return Status::InvalidArgument(
        fmt::format("--{} '{}': give a whole number from {} to {}", flag, *v, lo, hi));
  }
  return static_cast<int>(n);
}

// The database to read, or none: --db, else $FDM_CALIB_DB, else ./fdm-calib.sqlite if it exists.
std::optional<std::string> DatabasePath(const Args& args) {
  if (auto db = args.Get("db")) return *db;
  if (const char* env = std::getenv("FDM_CALIB_DB"); env && *env) return std::string(env);
  std::error_code ec;
  if (std::filesystem::exists("fdm-calib.sqlite", ec)) return std::string("fdm-calib.sqlite");
  return std::nullopt;
}

Result<pipeline::CalibratedProfile> ProfileFrom(const Args& args) {
  const std::string name = args.Get("profile").value_or(calibdb::kDefaultProfileName);
  const std::optional<std::string> path = DatabasePath(args);
  if (!path) {
    if (name != calibdb::kDefaultProfileName) {
      return Status::NotFound("profile '" + name +
                              "': there is no calibration database to find it in (give --db "
                              "FILE or set FDM_CALIB_DB)");
    }
    return pipeline::DefaultCalibratedProfile();
  }
  calibdb::OpenOptions open;
  open.mode = calibdb::OpenMode::kReadOnly;
  Result<calibdb::CalibrationDb> db = calibdb::CalibrationDb::Open(*path, open);
  if (!db) return db.error().WithContext(*path);
  Result<pipeline::CalibratedProfile> p = pipeline::LoadCalibratedProfile(*db, name);
  if (!p) return p.error().WithContext(*path);
  return p;
}

void PrintSteps(const pipeline::MethodResult& m, bool all) {
  const auto& steps = m.program.time.steps;
  if (steps.empty()) return;
  double lo = steps[0].seconds, hi = steps[0].seconds, sum = 0.0, platform = 0.0;
  for (const pipeline::StepTime& s : steps) {
    lo = std::min(lo, s.seconds);
    hi = std::max(hi, s.seconds);
    sum += s.seconds;
    platform += s.platform_s;
  }
  std::printf(
      "%s: %zu z steps, %.1f s each on average (%.1f to %.1f s, of which platform and "
      "settling %.2f s); heating %.0f s, homing %.0f s\n",
      std::string(slicer::SlicingMethodName(m.report.method)).c_str(), steps.size(),
      sum / steps.size(), lo, hi, platform / steps.size(), m.program.time.heating_s,
      m.program.time.homing_s);
  if (!all) return;
  for (size_t i = 0; i < steps.size(); ++i) {
    std::printf("  step %5zu  z %9.4f mm  starts %s  takes %8.2f s\n", i, steps[i].z_um * 1e-3,
                pipeline::FormatDuration(steps[i].start_s).c_str(), steps[i].seconds);
  }
}

Status Plan(const Args& args) {
  if (args.positional().empty()) return Status::InvalidArgument("no STL file given (see --help)");
  const auto out = args.Get("out");
  if (!out || out->empty()) return Status::InvalidArgument("--out DIR is required");
  FDM_ASSIGN_OR_RETURN(pipeline::Job job, JobFrom(args));
  FDM_ASSIGN_OR_RETURN(const int perimeters, IntFlag(args, "perimeters", 1, 20, 1));
  FDM_ASSIGN_OR_RETURN(job.threads, IntFlag(args, "threads", 1, 64, 0));
  job.gcode = args.Has("gcode");
  FDM_ASSIGN_OR_RETURN(const pipeline::CalibratedProfile profile, ProfileFrom(args));
  job.profile = profile.profile;
  job.flow = profile.flow.get();
  job.profile.roads.perimeters = perimeters;
  FDM_RETURN_IF_ERROR(LengthFlag(args, "road-width", job.profile.roads.road_width));
  if (auto fill = args.Get("fill")) {
    Result<roads::FillStyle> style = roads::ParseFillStyle(*fill);
    if (!style) return style.error().WithContext("--fill");
    job.profile.roads.fill = *style;
  }
  FDM_RETURN_IF_ERROR(pipeline::Validate(job.profile));
  pipeline::OutputOptions output;
  output.gcode = job.gcode;
  output.layer_pictures = !args.Has("no-layer-svgs");
  FDM_ASSIGN_OR_RETURN(output.section_y_mm, SectionYMm(args));

  // The output folder is checked before the job, which may take long.
  FDM_ASSIGN_OR_RETURN(OutputFolder folder, OutputFolder::Begin(*out));
  // Ctrl-C cancels the job and its writing, not what is printed after.
  auto run_job = [&]() -> Result<pipeline::JobResult> {
    JobRun run("fdmctl plan", args.Has("quiet"));
    FDM_ASSIGN_OR_RETURN(pipeline::JobResult r, pipeline::RunJob(job, run.control()));
    FDM_RETURN_IF_ERROR(pipeline::WriteJobOutput(r, folder.path(), output, run.control()));
    FDM_RETURN_IF_ERROR(folder.Commit());
    return r;
  };
  FDM_ASSIGN_OR_RETURN(const pipeline::JobResult result, run_job());

  if (args.Has("json")) {
    JsonWriter json;
    json.BeginObject().Member("out", *out).Member("profile", job.profile.name);
    json.Member("calibration", job.profile.calibration)
        .Member("built_in_profile", profile.built_in);
    json.Key("report");
    pipeline::WriteReportJson(json, result);
    json.EndObject();
    std::printf("%s\n", json.str().c_str());
    return Status::Ok();
  }
  const mesh::Vec3 size = mesh::Bounds(result.build.mesh.mesh).size();
  std::printf("build: %zu part%s, %.4f x %.4f x %.4f in; %zu slabs of %.4f in\n",
              result.parts.size(), result.parts.size() == 1 ? "" : "s", size.x / 25.4,
              size.y / 25.4, size.z / 25.4, result.slabs.slabs.size(), job.params.l_max.in());
  std::printf("profile: %s, fit %s%s\n", job.profile.name.c_str(), job.profile.calibration.c_str(),
              profile.built_in ? " (built-in defaults: no calibration database was found)" : "");
  std::printf("roads: %s fill, %d perimeter%s, %s standard width; parts %.3f cm3\n",
              std::string(roads::FillStyleName(job.profile.roads.fill)).c_str(),
              job.profile.roads.perimeters, job.profile.roads.perimeters == 1 ? "" : "s",
              FormatLength(job.profile.roads.road_width, LengthUnit::kInch).c_str(),
              result.parts_volume_mm3 / 1000.0);
  std::printf("%s", pipeline::ReportTable(result).c_str());
  for (const pipeline::MethodResult& m : result.methods) {
    if (m.report.sliver_area_mm2 > 0.0) {
      std::printf(
          "%s: %.3f mm2 narrower than the narrowest calibrated road (no road lays it); "
          "%llu pieces of %.3f mm2 or more listed in report.json\n",
          std::string(slicer::SlicingMethodName(m.report.method)).c_str(), m.report.sliver_area_mm2,
          static_cast<unsigned long long>(m.report.slivers), job.profile.roads.sliver_report_mm2);
    }
  }
  for (const pipeline::MethodResult& m : result.methods) PrintSteps(m, args.Has("steps"));
  if (std::optional<pipeline::MethodComparison> c = pipeline::CompareMethods(result)) {
    std::printf(
        "percent of uniform: fabrication time uniform %.1f conventional %.1f local %.1f; "
        "area-passes "
        "uniform %.1f conventional %.1f local %.1f\n",
        c->time_pct[0], c->time_pct[1], c->time_pct[2], c->area_pct[0], c->area_pct[1],
        c->area_pct[2]);
    std::printf(
        "local saves %.1f points of fabrication time and %.1f points of area-passes over "
        "conventional\n",
        c->time_points, c->area_points);
    if (c->split) {
      std::printf(
          "local-split: fabrication time %.1f, area-passes %.1f percent of uniform; saves %.1f "
          "points of time and %.1f of area-passes over conventional, %.1f and %.1f over local\n",
          c->split->time_pct, c->split->area_pct, c->split->time_points_conventional,
          c->split->area_points_conventional, c->split->time_points_local,
          c->split->area_points_local);
    }
  }
  std::printf("files written to %s\n", out->c_str());
  return Status::Ok();
}

#endif  // FDM_PIPELINE_CALIBDB

}  // namespace

int RunPlan(const std::vector<std::string>& argv) {
#if FDM_PIPELINE_CALIBDB
  return RunCommand("fdmctl plan", argv, Flags(), kHelp, Plan);
#else
  return RunCommand("fdmctl plan", argv, Flags(), kHelp, [](const Args&) {
    return Status::FailedPrecondition(
        "this fdmctl was built without the calibration database (FDM_CALIBDB=OFF); plan needs its "
        "flow curves");
  });
#endif
}

}  // namespace fdm::cli
