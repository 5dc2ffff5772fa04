// The width step between adjacent layer thicknesses at equal flow: how much two neighbouring
// curves disagree where one hands over to the other.
//
// Definition. For curves at h1 < h2, take the boundary thickness hb = sqrt(h1 h2) and a flow Q
// that both curves are valid for. Each curve predicts a width at hb for Q (FlowCurve::
// WidthAtThicknessMm: the continuous surface is evaluated at hb; a piecewise table, which knows
// only its own thickness, is carried by volume conservation, w h constant at equal flow). The
// step is w2(hb, Q) - w1(hb, Q). Curves of one continuous fit share their surface, so their step
// is zero; independent tables show a step wherever they disagree about the road's cross-section.
//
// Thread-safety: pure functions.
#pragma once

#include <vector>

#include "fdm/calibdb/flow_curve.h"
#include "fdm/common/units.h"

namespace fdm::calibdb {

struct ThicknessStep {
  Length lower;
  Length upper;
  Length boundary;                  // sqrt(lower * upper)
  bool common_flow = false;         // false when the two curves share no flow rate
  double min_flow_mm3_per_s = 0.0;  // the flows both curves are valid for
  double max_flow_mm3_per_s = 0.0;
  double mid_flow_mm3_per_s = 0.0;  // geometric mean of that range
  Length step_at_mid;               // signed, upper minus lower, at mid_flow
  Length max_abs_step;              // largest |step| over the common flows
};

// Steps between each pair of adjacent curves. REQUIRES: `curves` sorted by thickness.
std::vector<ThicknessStep> ThicknessSteps(const std::vector<FlowCurve>& curves);

}  // namespace fdm::calibdb
