// The job pipeline: one library that fdmctl and the daemon both call.
//
//   parts -> load (hash, read, weld, topology, shells) -> lay out in the envelope -> thick slabs
//   and sub-slabs -> per method: layers (slicer) -> roads per layer (roads library, the flow of
//   each road from the flow model at its region's thickness) -> order and travel -> program
//   (hwlink commands, layer index, totals, build-time estimate) -> G-code
//
// Each stage reports progress through RunControl and stops between layers when cancelled. Roads
// of different layers are made on worker threads; their order, the program and everything else
// depend only on the job, so identical jobs give identical results (and byte-identical program
// files). Nothing is written to disk here: job_output.h writes a result.
//
// Thread-safety: RunJob may run on several threads at once for different jobs; the FlowModel must
// allow concurrent calls (calibdb's does).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "fdm/common/result.h"
#include "fdm/hwlink/program_file.h"
#include "fdm/pipeline/job.h"
#include "fdm/pipeline/program_builder.h"
#include "fdm/pipeline/run_control.h"
#include "fdm/pipeline/step_roads.h"
#include "fdm/slicer/build_plan.h"
#include "fdm/slicer/slab_decomposition.h"

namespace fdm::pipeline {

// What a method's build costs: the table of `fdmctl plan`.
struct MethodReport {
  slicer::SlicingMethod method = slicer::SlicingMethod::kLocal;
  uint64_t z_steps = 0;
  uint64_t layers = 0;
  uint64_t roads = 0;
  double area_passes_mm2 = 0.0;
  double deposition_mm = 0.0;
  double travel_mm = 0.0;
  double naive_travel_mm = 0.0;  // the same roads in the order they were made
  double volume_mm3 = 0.0;
  double time_s = 0.0;           // the whole program's estimate
  double fabrication_s = 0.0;    // without warming up and homing, which every method shares
  uint64_t slivers = 0;          // reported one by one
  double sliver_area_mm2 = 0.0;  // all of them, summed over layers
  uint64_t open_contours_skipped = 0;
};

struct MethodResult {
  slicer::BuildPlan plan;
  std::vector<StepRoads> steps;  // empty when the job stopped after slicing
  std::vector<PlacedSliver> slivers;
  ProgramBuild program;
  std::string gcode;
  MethodReport report;
};

struct PartReport {
  std::string name;
  hwlink::SourcePart source;  // name, hash, bytes (of a file: 0 when the job made no roads)
  mesh::Vec3 offset_mm;
  mesh::Box3 bounds_mm;
  double volume_mm3 = 0.0;
  bool watertight = true;
};

struct JobResult {
  std::vector<PartReport> parts;
  slicer::Build build;
  slicer::SlabDecomposition slabs;
  double parts_volume_mm3 = 0.0;
  std::vector<MethodResult> methods;
  std::vector<std::string> warnings;  // e.g. a part that is not watertight; also sent to Warn
};

// Runs `job`. Errors: those of loading (NotFound, DataError naming the file), layout (DataError
// for a part outside the envelope or without facets), slicing (DataError for parts placed into
// each other, unless `job.allow_overlap`), roads (NotFound for a thickness the
// profile has no curve for, OutOfRange for a road width outside a curve), InvalidArgument for a
// local-split band narrower than two road widths of a calibrated thickness, Cancelled when
// `control` says so.
Result<JobResult> RunJob(const Job& job, const RunControl& control = {});

// The roads of every layer of `plan`, grouped by z step and thickness and ordered. Used by RunJob
// and for plans that do not come from the slicer (the calibration block). `stage` names the
// stage in progress reports.
struct PlanRoads {
  std::vector<StepRoads> steps;
  std::vector<PlacedSliver> slivers;
  double sliver_area_mm2 = 0.0;
  uint64_t open_contours_skipped = 0;
};
Result<PlanRoads> LayPlanRoads(const slicer::BuildPlan& plan, const slicer::FlowModel& flow,
                               const roads::RoadOptions& options, int threads,
                               const RunControl& control, std::string_view stage);

}  // namespace fdm::pipeline
