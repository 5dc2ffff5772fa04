#include "test_util.h"

#include <algorithm>

#include "fdm/calibdb/calibration_block.h"

namespace fdm::calibdb::testing {

std::vector<FitPoint> SyntheticPoints(const ContinuousCoefficients& k, double v, int per_thickness,
                                      double noise_mm) {
  std::vector<FitPoint> out;
  int n = 0;
  for (Length h : CalibrationBlockThicknesses()) {
    for (int i = 0; i < per_thickness; ++i) {
      // A road is at least as wide as it is tall: the thickest layer starts above 0.33 mm.
      const double lo = std::max(0.33, h.mm() + 0.03);
      const double w = lo + (0.95 - lo) * i / (per_thickness - 1.0);
      // The flow that lays w under k, then the measured width with a little noise.
      const double q = (w - k.c0_mm - k.c1 * h.mm()) * h.mm() * v / (k.k0 + k.k1_per_mm * h.mm());
      const double noise = noise_mm * ((n * 7919) % 11 - 5) / 5.0;
      out.push_back({h, q, Length::Mm(TrueWidth(k, h.mm(), v, q) + noise)});
      ++n;
    }
  }
  return out;
}

std::vector<Measurement> AsMeasurements(const std::vector<FitPoint>& points) {
  std::vector<Measurement> out;
  for (const FitPoint& p : points) {
    Measurement m;
    m.thickness = p.thickness;
    m.flow_mm3_per_s = p.flow_mm3_per_s;
    m.width = p.width;
    m.position = "north face";
    out.push_back(m);
  }
  return out;
}

}  // namespace fdm::calibdb::testing
