// Per-measurement residuals of a set of curves, and the outliers among them found by a robust
// rule, so that one mistyped width is named instead of buried in the rms.
//
// Rule (Iglewicz and Hoaglin's modified z-score): r is measured minus fitted width, m the median
// of all r, MAD the median of |r - m|, floored at kMinMadMm so that a fit through nearly exact
// points does not flag gauge resolution. A measurement is flagged when
//     0.6745 |r - m| / MAD > 3.5,
// i.e. when it lies more than 3.5 robust standard deviations (1.4826 MAD each, about 5.2 MAD)
// from the median. Medians, unlike the rms, are not moved by the outlier itself.
//
// Thread-safety: pure functions.
#pragma once

#include <cstdint>
#include <vector>

#include "fdm/calibdb/flow_curve.h"
#include "fdm/calibdb/records.h"

namespace fdm::calibdb {

inline constexpr double kOutlierZ = 3.5;     // modified z-score beyond which a point is flagged
inline constexpr double kMinMadMm = 0.0025;  // about 0.0001 in, a caliper's resolution

struct MeasurementResidual {
  int64_t measurement_id = 0;
  Length thickness;
  double flow_mm3_per_s = 0.0;
  Length width;         // measured
  bool fitted = false;  // false when no curve is at its thickness
  Length predicted;     // the curve's width at its flow (fitted only)
  Length residual;      // measured - predicted
  double z = 0.0;       // modified z-score
  bool flagged = false;
};

struct ResidualReport {
  std::vector<MeasurementResidual> rows;  // in the order of the measurements given
  Length median;
  Length mad;    // after the floor
  Length bound;  // |r - median| beyond this is flagged
  std::vector<int64_t> flagged_ids;
};

// Residuals of `measurements` against `curves` (a measurement belongs to the curve within
// kSameThicknessMm of its block layer).
ResidualReport ComputeResiduals(const std::vector<FlowCurve>& curves,
                                const std::vector<Measurement>& measurements);

}  // namespace fdm::calibdb
