// The calibration block of a run as a machine program: what `fdmctl calib program` writes.
//
// The program is the pipeline's (pipeline::BuildProgram): HOME, the chamber and liquefier heated
// to the run's temperatures and waited for, then per layer of the block, bottom to top, one
// Z_STEP at the layer's top and the band's planned roads: one straight road per planned width,
// parallel to x over the block's length, commanded at the plan's width and flow, spaced
// kCalibrationRoadSpacing apart in y so they never merge; then END. Successive layers lay their
// roads in alternate directions, so each layer starts where the last one ended.
//
// Thread-safety: pure.
#pragma once

#include <string>
#include <vector>

#include "fdm/calibdb/calibration_block.h"
#include "fdm/calibdb/measurement_sheet.h"
#include "fdm/common/result.h"
#include "fdm/common/units.h"
#include "fdm/hwlink/program_file.h"
#include "fdm/pipeline/build_profile.h"

namespace fdm::pipeline {

// Where the block's corner nearest home is laid: one inch from home in x and y.
inline constexpr double kCalibrationBlockOffsetMm = 25.4;
// Centre to centre of adjacent roads of a layer: a quarter inch, ten times the widest planned
// road (0.030 in), so no two beads touch.
inline constexpr double kCalibrationRoadSpacingMm = 6.35;

// The run's block `plan` with its planned `roads` (PlanRoads: one per band and width) for
// `profile` (its temperatures those of the run), the flow model's `head_speed_mm_s`. `run_uid`
// is named in the program header's method. OutOfRange naming the value when a width,
// flow or z does not fit a command; InvalidArgument for an invalid profile or a band without
// roads.
Result<hwlink::ProgramFile> CalibrationBlockProgram(const calibdb::CalibrationBlockPlan& plan,
                                                    const std::vector<calibdb::PlannedRoad>& roads,
                                                    const BuildProfile& profile,
                                                    double head_speed_mm_s,
                                                    const std::string& run_uid);

}  // namespace fdm::pipeline
