// Fitting flow curves to measured road widths by linear least squares (Eigen, in the .cc only).
//
//   continuous     w = (Q / (h v)) (k0 + k1 h) + c0 + c1 h, one set of coefficients for all
//                  thicknesses. With one thickness only k0 and c0 are fitted (k1 = 0 and c1 is
//                  the stadium road's 1 - pi/4), since the thickness terms cannot be told apart.
//   piecewise_log  per thickness, w = a + b ln Q + sum_j c_j max(0, ln Q - ln K_j): a chain of
//                  `segments` logarithmic pieces joined at knots K_j placed at quantiles of the
//                  measured flows, stored as the knots of a piecewise_log table.
//
// A curve's valid range is the widths it predicts over the flows measured at its thickness: no
// curve reaches beyond its data. A fit that would not rise with flow is refused, not stored.
//
// Thread-safety: pure functions.
#pragma once

#include <vector>

#include "fdm/calibdb/flow_curve.h"
#include "fdm/common/result.h"
#include "fdm/common/units.h"

namespace fdm::calibdb {

// One measured road: the layer it was in, the commanded flow, the width measured.
struct FitPoint {
  Length thickness;
  double flow_mm3_per_s = 0.0;
  Length width;
};

struct FitOptions {
  FlowModelKind model = FlowModelKind::kContinuous;
  int segments = 1;  // piecewise_log only: logarithmic pieces per thickness, 1 to 8
  double head_speed_mm_per_s = 0.0;
};

// How far the measurements at one thickness lie from its fitted curve (measured - fitted).
struct CurveResidual {
  Length thickness;
  int points = 0;
  double rms_mm = 0.0;
  double max_abs_mm = 0.0;
};

struct FittedCurves {
  FlowModelKind model = FlowModelKind::kContinuous;
  std::vector<FlowCurve> curves;         // thinnest first
  std::vector<CurveResidual> residuals;  // one per curve, same order
  int points = 0;
  double rms_mm = 0.0;  // over all points
};

// Thicknesses closer than this are the same layer thickness (0.5 micrometre).
inline constexpr double kSameThicknessMm = 5e-4;

// Fits `points`. InvalidArgument when a value is not positive and finite, a thickness has fewer
// than two different flow rates or too few points for the model (the message says how many are
// needed), the least-squares problem is rank deficient, or the fitted curve does not rise.
Result<FittedCurves> FitFlowCurves(const std::vector<FitPoint>& points, const FitOptions& options);

}  // namespace fdm::calibdb
