// Roads to the machine program: the one place where roads become hwlink commands.
//
// The program is HOME, the chamber and liquefier temperatures (each waited for), then per z step
// one Z_STEP per thickness group (the platform moves on the first), and per road a TRAVEL to its
// start (unless the head is there) and ROAD commands through its points, split where a command
// would exceed 255 points or the 240 bytes a frame holds; then END. Every ROAD carries its
// road's width (to the micrometre) and flow (to the nanolitre per second), both from the road,
// which took them from the flow model. The totals and the layer index's start times come from
// the commands as encoded, so they agree with what the machine is sent.
//
// Thread-safety: pure.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "fdm/common/result.h"
#include "fdm/hwlink/program_file.h"
#include "fdm/pipeline/build_profile.h"
#include "fdm/pipeline/step_roads.h"
#include "fdm/pipeline/time_estimate.h"

namespace fdm::pipeline {

struct ProgramBuild {
  hwlink::ProgramFile program;
  std::vector<hwlink::Command> commands;  // as encoded in program.commands
  std::vector<roads::RoadKind> kinds;     // for each command: the kind of road a ROAD lays
  TimeEstimate time;
  double volume_mm3 = 0.0;  // the sum over ROAD commands of flow x length / head speed
};

// `head_speed_mm_s` is the flow model's. OutOfRange when a road's width or flow does not fit the
// command's field (naming the value), InvalidArgument for an invalid profile.
Result<ProgramBuild> BuildProgram(std::span<const StepRoads> steps, const BuildProfile& profile,
                                  double head_speed_mm_s, std::string method,
                                  std::vector<hwlink::SourcePart> parts);

// The volume a ROAD command lays from `from`, cubic millimetres: flow x length / head speed.
double RoadVolumeMm3(const hwlink::Road& road, hwlink::PointUm from, double head_speed_mm_s);

}  // namespace fdm::pipeline
