#include "fdm/pipeline/calibration_block_program.h"

#include <fmt/format.h>

#include <cmath>

#include "fdm/pipeline/program_builder.h"
#include "fdm/pipeline/step_roads.h"

namespace fdm::pipeline {

Result<hwlink::ProgramFile> CalibrationBlockProgram(const calibdb::CalibrationBlockPlan& plan,
                                                    const std::vector<calibdb::PlannedRoad>& roads,
                                                    const BuildProfile& profile,
                                                    double head_speed_mm_s,
                                                    const std::string& run_uid) {
  std::vector<std::vector<const calibdb::PlannedRoad*>> by_band(plan.bands.size());
  for (const calibdb::PlannedRoad& r : roads) {
    if (r.band < 0 || static_cast<size_t>(r.band) >= by_band.size()) {
      return Status::InvalidArgument(
          fmt::format("planned road of band {} is outside the block's "
                      "{} bands",
                      r.band + 1, plan.bands.size()));
    }
    by_band[r.band].push_back(&r);
  }
  for (size_t b = 0; b < by_band.size(); ++b) {
    if (by_band[b].empty()) {
      return Status::InvalidArgument(fmt::format("band {} of the block has no roads", b + 1));
    }
  }
  const auto um = [](double mm) { return static_cast<int64_t>(std::llround(mm * 1000.0)); };
  const int64_t x0 = um(kCalibrationBlockOffsetMm);
  const int64_t x1 = um(kCalibrationBlockOffsetMm + plan.size_x.mm());
  std::vector<StepRoads> steps;
  steps.reserve(plan.layers.size());
  for (size_t i = 0; i < plan.layers.size(); ++i) {
    const calibdb::PlannedLayer& layer = plan.layers[i];
    RoadGroup group;
    group.thickness_mm = layer.thickness.mm();
    const std::vector<const calibdb::PlannedRoad*>& band = by_band[layer.band];
    for (size_t k = 0; k < band.size(); ++k) {
      // Odd layers run the other way, in reverse order of the roads, from where the last ended.
      const bool back = i % 2 == 1;
      const size_t slot = back ? band.size() - 1 - k : k;
      const calibdb::PlannedRoad& r = *band[slot];
      const int64_t y = um(kCalibrationBlockOffsetMm +
                           kCalibrationRoadSpacingMm * (static_cast<double>(slot) + 1));
      roads::LaidRoad laid;
      laid.road.kind = roads::RoadKind::kFill;
      laid.road.width_mm = r.width.mm();
      laid.road.flow_mm3_per_s = r.flow_mm3_per_s;
      laid.road.points = {{back ? x1 : x0, y}, {back ? x0 : x1, y}};
      group.ordered.roads.push_back(std::move(laid));
    }
    steps.push_back(StepRoads{layer.z_top.mm(), {std::move(group)}});
  }
  FDM_ASSIGN_OR_RETURN(
      ProgramBuild build,
      BuildProgram(
          steps, profile, head_speed_mm_s,
          fmt::format("calibration block of run {}, {} layers", run_uid, plan.layers.size()), {}));
  return std::move(build.program);
}

}  // namespace fdm::pipeline
