#include "fdm/sim/material.h"

#include <algorithm>

namespace fdm::sim {

double StadiumAreaMm2(double width_mm, double thickness_mm) {
  return thickness_mm * (width_mm - kStadiumSides * thickness_mm);
}

double RoadHeadSpeedMmS(double flow_mm3_s, double width_mm, double thickness_mm) {
  const double area = StadiumAreaMm2(width_mm, thickness_mm);
  if (!(area > 0.0) || !(flow_mm3_s > 0.0)) return 0.0;
  return flow_mm3_s / area;
}

double LaidWidthMm(const MaterialModel& m, double flow_mm3_s, double thickness_mm,
                   double speed_mm_s, double liquefier_c, double chamber_c) {
  const double h = thickness_mm;
  const double f_liq = std::clamp(
      1.0 - m.liquefier_narrowing_per_c_mm * (liquefier_c - m.nominal_liquefier_c) * h, 0.5, 1.5);
  const double f_ch =
      std::clamp(1.0 + m.chamber_widening_per_c * (m.nominal_chamber_c - chamber_c), 0.5, 1.5);
  const double w =
      flow_mm3_s / (h * speed_mm_s) * (m.k0 + m.k1_per_mm * h) * f_liq * f_ch + m.c1 * h;
  return std::max(0.0, w);
}

}  // namespace fdm::sim
