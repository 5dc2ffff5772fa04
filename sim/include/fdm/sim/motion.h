// Motion: how long the machine takes to move. Every move is acceleration-limited: the head (or
// the platform) accelerates at its limit, cruises, and decelerates (a trapezoid, or a triangle
// when the move is too short to reach the speed).
//
// Junction rule: every command's motion starts and ends at rest (the machine executes one
// command at a time and does not look ahead). Inside a ROAD's polyline, corners are taken at the
// junction-deviation speed v^2 = a d sin(t/2) / (1 - sin(t/2)) for a turn of t (straight on: full
// speed, reversal: stop), lowered by a backward and a forward pass where a segment is too short
// to reach or shed it.
//
// Per-axis limits: a segment of direction u moves at most at min_i(v_i / |u_i|) and accelerates
// at most at min_i(a_i / |u_i|) over the axes it uses; a corner takes the smaller acceleration of
// its two segments.
//
// Thread-safety: pure functions.
#pragma once

#include <span>

#include "fdm/sim/machine_model.h"

namespace fdm::sim {

struct XY {
  double x = 0.0, y = 0.0;
};

// The time of a straight move of `length_mm` from v0 to v1, cruising at most at `v_max`, at
// acceleration `accel`. REQUIRES: v0, v1 <= v_max and each reachable from the other.
double TrapezoidSeconds(double length_mm, double v0, double v1, double v_max, double accel);

// The time of a polyline through `points` (from points[0]) at `speed_mm_s`, from rest to rest,
// in the xy plane of `model`. REQUIRES: speed_mm_s > 0.
double PolylineSeconds(std::span<const XY> points, double speed_mm_s, const MachineModel& model);

// The platform's move of `dz_mm` (either sign) from rest to rest, without the settle time.
double PlatformSeconds(double dz_mm, const MachineModel& model);

// The speed and acceleration limits of a segment along unit direction (ux, uy).
struct SegmentLimits {
  double speed_mm_s = 0.0;
  double accel_mm_s2 = 0.0;
};
SegmentLimits LimitsAlong(double ux, double uy, const MachineModel& model);

}  // namespace fdm::sim
