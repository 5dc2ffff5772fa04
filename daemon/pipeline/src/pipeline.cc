#include "fdm/pipeline/pipeline.h"

#include <fmt/format.h>

#include <algorithm>
#include <map>
#include <mutex>
#include <thread>

#include "fdm/pipeline/gcode_writer.h"
#include "fdm/roads/layer_roads.h"

namespace fdm::pipeline {
namespace {

using slicer::SlicingMethodName;

Status CancelledAt(std::string_view where) {
  return Status::Cancelled(
      fmt::format("the job was cancelled during {}; nothing was written", where));
}

uint64_t HashMesh(const mesh::Mesh& m, uint64_t* bytes) {
  const auto* v = reinterpret_cast<const uint8_t*>(m.vertices.data());
  const auto* f = reinterpret_cast<const uint8_t*>(m.facets.data());
  const size_t nv = m.vertices.size() * sizeof(mesh::Vec3),
               nf = m.facets.size() * sizeof(mesh::Facet);
  *bytes = nv + nf;
  return hwlink::Fnv1a64({f, nf}, hwlink::Fnv1a64({v, nv}));
}

struct LoadedPart {
  slicer::PartPlacement placement;
  hwlink::SourcePart source;
};

// `fingerprint`: also hash the file's bytes for the program's header, as they are read.
Result<LoadedPart> LoadPart(const JobPart& part, const mesh::MeshLoadOptions& load,
                            bool fingerprint) {
  LoadedPart out;
  out.source.name = part.name;
  if (part.mesh) {
    out.source.hash = HashMesh(*part.mesh, &out.source.bytes);
    FDM_ASSIGN_OR_RETURN(mesh::PreparedMesh m, mesh::PrepareMesh(*part.mesh, part.name, load));
    out.placement = {part.name, std::move(m), part.corner_mm};
    return out;
  }
  // The fingerprint of the bytes as the mesh loader reads them: the file is read once, so a
  // pipe works and the hash is of exactly the bytes the mesh came from.
  mesh::MeshLoadOptions options = load;
  if (fingerprint) {
    out.source.hash = hwlink::Fnv1a64({});
    options.stl.observe_bytes = [&out](std::string_view b) {
      out.source.hash =
          hwlink::Fnv1a64({reinterpret_cast<const uint8_t*>(b.data()), b.size()}, out.source.hash);
      out.source.bytes += b.size();
    };
  }
  Result<mesh::PreparedMesh> m = mesh::LoadMesh(part.path, options);
  if (!m) return m.error();
  out.placement = {part.name, std::move(*m), part.corner_mm};
  return out;
}

// One layer to lay: which step and region layer, and the number that picks its raster direction
// and seam (its part's count of z steps below it; for a local-split thick interior, its part's
// count of z steps with thick interiors below it, so stacked interiors alternate whatever the
// number of thin layers they span).
struct LayerTask {
  uint32_t step = 0;
  slicer::LayerRef ref;
  int number = 0;
};

std::vector<LayerTask> Tasks(const slicer::BuildPlan& plan) {
  std::vector<LayerTask> tasks;
  std::map<uint32_t, int> part_steps, part_interior_steps;
  for (uint32_t s = 0; s < plan.steps.size(); ++s) {
    std::map<uint32_t, int> here, here_interior;
    for (const slicer::LayerRef& ref : plan.steps[s].layers) {
      const uint32_t part = plan.regions[ref.region].part;
      const bool interior =
          plan.regions[ref.region].layers[ref.layer].role == slicer::LayerRole::kInterior;
      std::map<uint32_t, int>& counts = interior ? here_interior : here;
      counts.emplace(part, (interior ? part_interior_steps : part_steps)[part]);
      tasks.push_back({s, ref, counts[part]});
    }
    for (const auto& [part, n] : here) part_steps[part] = n + 1;
    for (const auto& [part, n] : here_interior) part_interior_steps[part] = n + 1;
  }
  return tasks;
}

// A local-split band is a ring: its loops are offset from both its edges, so it must hold two
// road widths or its roads leave it uncovered.
Status CheckSplitBand(const slicer::SlicingParameters& params, const roads::RoadOptions& roads) {
  for (Length t : params.thicknesses) {
    const Length w = roads::RoadWidthFor(roads, t);
    if (params.split_band.mm() < 2.0 * w.mm() - 1e-9) {
      return Status::InvalidArgument(fmt::format(
          "the split band {} is narrower than two road widths ({} at the {} layer): its roads "
          "would leave it uncovered",
          FormatLength(params.split_band, LengthUnit::kInch),
          FormatLength(Length::Mm(2.0 * w.mm()), LengthUnit::kInch),
          FormatLength(t, LengthUnit::kInch)));
    }
  }
  return Status::Ok();
}

}  // namespace

Result<PlanRoads> LayPlanRoads(const slicer::BuildPlan& plan, const slicer::FlowModel& flow,
                               const roads::RoadOptions& options, int threads,
                               const RunControl& control, std::string_view stage) {
  FDM_RETURN_IF_ERROR(roads::Validate(options));
  const std::vector<LayerTask> tasks = Tasks(plan);
  std::vector<std::optional<roads::LayerRoads>> laid(tasks.size());
  std::atomic<size_t> next{0}, done{0};
  std::atomic<bool> stop{false};
  std::mutex error_mutex;
  Status error;
  auto work = [&](bool report) {
    for (;;) {
      if (stop.load() || control.cancelled()) return;
      const size_t i = next.fetch_add(1);
      if (i >= tasks.size()) return;
      const slicer::Layer& layer = plan.regions[tasks[i].ref.region].layers[tasks[i].ref.layer];
      Result<roads::LayerRoads> r = roads::PlanLayerRoads(
          layer.contours, Length::Mm(layer.thickness_mm), flow, options, tasks[i].number);
      if (!r) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (error.ok()) {
          error = r.error().WithContext(fmt::format("layer at z {:.4f} mm of region {}",
                                                    layer.z_top_mm, tasks[i].ref.region));
        }
        stop.store(true);
        return;
      }
      laid[i] = std::move(*r);
      const size_t d = done.fetch_add(1) + 1;
      if (report) control.Report(stage, 0.95 * static_cast<double>(d) / tasks.size());
    }
  };
  unsigned n = threads > 0 ? static_cast<unsigned>(threads)
                           : std::min(8u, std::max(1u, std::thread::hardware_concurrency()));
  n = std::min<unsigned>(n, static_cast<unsigned>(std::max<size_t>(1, tasks.size())));
  std::vector<std::thread> workers;
  for (unsigned t = 1; t < n; ++t) workers.emplace_back(work, false);
  work(true);
  for (std::thread& t : workers) t.join();
  if (!error.ok()) return error;
  if (control.cancelled()) return CancelledAt(stage);

  PlanRoads out;
  roads::GridPoint head{0, 0};
  size_t t = 0;
  for (uint32_t s = 0; s < plan.steps.size(); ++s) {
    if (control.cancelled()) return CancelledAt(stage);
    StepRoads step;
    step.z_mm = plan.steps[s].z_mm;
    // Groups by thickness, thinnest first; in a group, the layers in plan order.
    std::map<int64_t, std::vector<size_t>> by_thickness;
    // A layer's own thickness: a region's stack may mix thicknesses (a slab cut short by a
    // flat face), and each layer is laid with the flow of its own.
    auto thickness_of = [&](const LayerTask& task) {
      return plan.regions[task.ref.region].layers[task.ref.layer].thickness_mm;
    };
    for (; t < tasks.size() && tasks[t].step == s; ++t) {
      by_thickness[std::llround(thickness_of(tasks[t]) * 1e6)].push_back(t);
    }
    for (const auto& [key, members] : by_thickness) {
      RoadGroup g;
      g.thickness_mm = thickness_of(tasks[members.front()]);
      std::vector<const roads::LayerRoads*> layers;
      for (size_t i : members) {
        const roads::LayerRoads& l = *laid[i];
        g.layers.push_back(tasks[i].ref);
        g.sliver_area_mm2.push_back(l.sliver_area_mm2);
        layers.push_back(&l);
        out.sliver_area_mm2 += l.sliver_area_mm2;
        out.open_contours_skipped += l.open_contours_skipped;
        for (const roads::Sliver& sl : l.slivers) {
          out.slivers.push_back({step.z_mm, tasks[i].ref.region, sl});
        }
      }
      g.ordered = roads::OrderRoads(layers, head);
      head = g.ordered.end;
      step.groups.push_back(std::move(g));
    }
    out.steps.push_back(std::move(step));
    control.Report(stage, 0.95 + 0.05 * (s + 1) / plan.steps.size());
  }
  return out;
}

Result<JobResult> RunJob(const Job& job, const RunControl& control) {
  if (job.parts.empty()) return Status::InvalidArgument("the job has no parts");
  if (job.methods.empty()) return Status::InvalidArgument("the job has no slicing method");
  FDM_RETURN_IF_ERROR(slicer::Validate(job.params));
  if (job.roads) {
    if (!job.flow) return Status::InvalidArgument("the job has no flow model");
    FDM_RETURN_IF_ERROR(Validate(job.profile));
    if (std::find(job.methods.begin(), job.methods.end(), slicer::SlicingMethod::kLocalSplit) !=
        job.methods.end()) {
      FDM_RETURN_IF_ERROR(CheckSplitBand(job.params, job.profile.roads));
    }
  }

  JobResult result;
  std::vector<slicer::PartPlacement> placements;
  std::vector<hwlink::SourcePart> sources;
  std::vector<bool> watertight;
  for (size_t i = 0; i < job.parts.size(); ++i) {
    if (control.cancelled()) return CancelledAt("loading the parts");
    control.Report("load", static_cast<double>(i) / job.parts.size());
    FDM_ASSIGN_OR_RETURN(LoadedPart p, LoadPart(job.parts[i], job.load, job.roads));
    watertight.push_back(p.placement.part.watertight());
    // A part without facets is refused by the layout; it gets no warning first.
    if (!watertight.back() && !p.placement.part.mesh.facets.empty()) {
      result.warnings.push_back(
          fmt::format("{} is not watertight ({} open edges){}", p.placement.name,
                      p.placement.part.report.open_edges,
                      job.load.repair ? "" : "; --repair closes simple holes"));
      control.Warn(result.warnings.back());
    }
    sources.push_back(p.source);
    placements.push_back(std::move(p.placement));
  }
  control.Report("load", 1.0);
  Result<slicer::Build> build = slicer::LayOutBuild(std::move(placements), job.layout);
  if (!build) {
    // A part that leaves the envelope (or has no facets) is a fault of the input data.
    if (build.error().code() == StatusCode::kInvalidArgument) {
      return Status::DataError(build.error().message());
    }
    return build.error();
  }
  result.build = std::move(*build);
  for (size_t i = 0; i < result.build.parts.size(); ++i) {
    const slicer::PlacedPart& placed = result.build.parts[i];
    PartReport r;
    r.name = placed.name;
    r.source = sources[i];
    r.offset_mm = placed.offset_mm;
    r.bounds_mm = placed.bounds_mm;
    r.watertight = watertight[i];
    result.parts.push_back(std::move(r));
  }
  for (size_t s = 0; s < result.build.mesh.shells.shells.size(); ++s) {
    const double v = result.build.mesh.shells.shells[s].volume_mm3;
    result.parts_volume_mm3 += v;
    const uint32_t part = s < result.build.shell_part.size() ? result.build.shell_part[s] : 0;
    if (part < result.parts.size()) result.parts[part].volume_mm3 += v;
  }
  if (control.cancelled()) return CancelledAt("laying out the build");
  control.Report("slice", 0.0);
  slicer::Build& placed = result.build;
  FDM_ASSIGN_OR_RETURN(result.slabs,
                       slicer::DecomposeIntoSlabs(placed.mesh, job.params, placed.shell_part));
  if (!result.slabs.part_overlaps.empty()) {
    if (!job.allow_overlap) return slicer::OverlapError(placed, result.slabs.part_overlaps);
    placed.shell_part = slicer::UniteOverlappingParts(placed, result.slabs.part_overlaps);
    if (control.cancelled()) return CancelledAt("slicing");
    FDM_ASSIGN_OR_RETURN(result.slabs,
                         slicer::DecomposeIntoSlabs(placed.mesh, job.params, placed.shell_part));
  }
  control.Report("slice", 1.0);
  for (slicer::SlicingMethod method : job.methods) {
    const std::string name(SlicingMethodName(method));
    if (control.cancelled()) return CancelledAt("slicing " + name);
    MethodResult m;
    control.Report("slice " + name, 0.0);
    FDM_ASSIGN_OR_RETURN(m.plan, slicer::PlanLayers(result.build.mesh, result.slabs, method,
                                                    result.build.shell_part));
    control.Report("slice " + name, 1.0);
    MethodReport& rep = m.report;
    rep.method = method;
    rep.z_steps = m.plan.summary.machine_steps;
    rep.layers = m.plan.summary.layers;
    rep.area_passes_mm2 = m.plan.summary.area_passes_mm2;
    if (job.roads) {
      const double head_speed = job.flow->HeadSpeedMmPerS();
      FDM_ASSIGN_OR_RETURN(PlanRoads laid, LayPlanRoads(m.plan, *job.flow, job.profile.roads,
                                                        job.threads, control, "roads " + name));
      if (control.cancelled()) return CancelledAt("the program for " + name);
      control.Report("program " + name, 0.0);
      FDM_ASSIGN_OR_RETURN(m.program,
                           BuildProgram(laid.steps, job.profile, head_speed, name, sources));
      control.Report("program " + name, 1.0);
      for (const StepRoads& s : laid.steps) {
        for (const RoadGroup& g : s.groups) rep.naive_travel_mm += g.ordered.naive_travel_mm;
      }
      const hwlink::ProgramTotals& t = m.program.program.header.totals;
      rep.roads = t.roads;
      rep.deposition_mm = t.deposition_um * 1e-3;
      rep.travel_mm = t.travel_um * 1e-3;
      rep.volume_mm3 = m.program.volume_mm3;
      rep.time_s = m.program.time.total_s;
      rep.fabrication_s =
          m.program.time.total_s - m.program.time.heating_s - m.program.time.homing_s;
      rep.slivers = laid.slivers.size();
      rep.sliver_area_mm2 = laid.sliver_area_mm2;
      rep.open_contours_skipped = laid.open_contours_skipped;
      m.steps = std::move(laid.steps);
      m.slivers = std::move(laid.slivers);
      if (job.gcode) {
        if (control.cancelled()) return CancelledAt("the G-code for " + name);
        control.Report("gcode " + name, 0.0);
        m.gcode = GcodeFromProgram(m.program.commands, m.program.kinds, job.profile, head_speed,
                                   "fdmd plan, " + name + " slicing");
        control.Report("gcode " + name, 1.0);
      }
    }
    result.methods.push_back(std::move(m));
  }
  return result;
}

}  // namespace fdm::pipeline
