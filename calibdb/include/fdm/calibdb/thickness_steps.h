// The width step between adjacent layer thicknesses: how much wider (or narrower) the machine lays
// a road on one side of a thickness change than on the other when the slicer commands the same
// width on both sides. That is what the thesis' paper gauge saw on the block's walls.
//
// Definition. The slicer asks each thickness's curve for the flow of the commanded width W; the
// machine then lays W plus that curve's error at W. The error is estimated from the measurements
// at the curve's thickness: their mean residual (measured minus fitted width), taken as constant
// over the measured widths. For curves at h1 < h2 the step is
//     step = mean residual at h2 - mean residual at h1,
// the difference in width of the roads laid on each side of the change at equal commanded width.
// A set of curves that reproduces the machine has step 0 whatever the road's geometry (the
// (1 - pi/4)(h2^2 - h1^2)/sqrt(h1 h2) of a rounded road is the model's, not an error); a curve
// that predicts too wide at one thickness shows as a step there, whichever model it belongs to.
// Without measurements at both thicknesses (defaults, entered tables) there is no step to state.
//
// Thread-safety: pure functions.
#pragma once

#include <vector>

#include "fdm/calibdb/fitting.h"
#include "fdm/calibdb/flow_curve.h"
#include "fdm/common/units.h"

namespace fdm::calibdb {

struct ThicknessStep {
  Length lower;
  Length upper;
  bool measured = false;  // false when either thickness has no measurements
  int lower_points = 0;   // measurements behind each side's mean residual
  int upper_points = 0;
  Length lower_bias;  // mean residual (measured - fitted) at each thickness
  Length upper_bias;
  Length step;  // upper_bias - lower_bias: signed, upper minus lower
};

// Steps between each pair of adjacent curves, from the measurements `points` (matched to a curve
// when their thickness is within kSameThicknessMm of its thickness; others are ignored).
// REQUIRES: `curves` sorted by thickness.
std::vector<ThicknessStep> ThicknessSteps(const std::vector<FlowCurve>& curves,
                                          const std::vector<FitPoint>& points);

}  // namespace fdm::calibdb
