// The build-time estimate of a machine program, from its commands and the machine's limits.
//
// - Motion: every move is acceleration-limited (trapezoidal velocity: accelerate at the limit,
//   cruise at the speed, decelerate). A road's polyline, over consecutive ROAD commands, is one
//   continuous motion at the profile's head speed: it starts and ends at rest, and each corner is
//   taken at the speed junction deviation allows, v^2 = a d sin(t/2) / (1 - sin(t/2)) for a turn
//   of t between directions (Grbl's rule; straight on: full speed, reversal: stop), lowered
//   where the segments before or after are too short to reach it or stop from it (a backward and
//   a forward pass). A TRAVEL is one move from rest to rest at its own speed.
// - Per z step: the platform's move (trapezoidal, at the platform's speed and acceleration) and
//   the settle time. A Z_STEP at the height the platform is already at (another thickness at the
//   same step) costs nothing.
// - Heaters: SET_TEMPERATURE with wait costs (target - current) / heating rate of that heater,
//   from the ambient temperature at the start; without wait, nothing. HOME costs the homing time,
//   DWELL its time.
//
// Thread-safety: pure.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "fdm/hwlink/commands.h"
#include "fdm/pipeline/build_profile.h"

namespace fdm::pipeline {

// One machine z step: from its first Z_STEP to the next step's.
struct StepTime {
  uint32_t z_um = 0;
  uint64_t first_command = 0;
  double start_s = 0.0;     // from the start of the program
  double seconds = 0.0;     // the whole step
  double platform_s = 0.0;  // platform move and settle
};

struct TimeEstimate {
  double total_s = 0.0;
  double heating_s = 0.0;
  double homing_s = 0.0;
  double deposition_s = 0.0;  // laying roads
  double travel_s = 0.0;
  double platform_s = 0.0;  // all z steps' platform moves and settling
  double dwell_s = 0.0;
  std::vector<StepTime> steps;
};

// The time of a move of `length_mm` starting at speed v0 and ending at v1 (mm/s), cruising at
// most at `v_max`, accelerating and decelerating at `accel`. REQUIRES: v0, v1 <= v_max and
// reachable (v1^2 <= v0^2 + 2 a L, and the reverse).
double TrapezoidSeconds(double length_mm, double v0, double v1, double v_max, double accel);

// REQUIRES: head_speed_mm_s > 0; limits valid (Validate of BuildProfile).
TimeEstimate EstimateBuildTime(std::span<const hwlink::Command> commands,
                               const MachineLimits& limits, double head_speed_mm_s);

}  // namespace fdm::pipeline
