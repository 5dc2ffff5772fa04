#include "fdm/sim/motion.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace fdm::sim {

double TrapezoidSeconds(double length_mm, double v0, double v1, double v_max, double accel) {
  if (length_mm <= 0.0) return 0.0;
  const double peak2 = (2.0 * accel * length_mm + v0 * v0 + v1 * v1) / 2.0;
  if (peak2 <= v_max * v_max) {
    return (2.0 * std::sqrt(peak2) - v0 - v1) / accel;
  }
  const double d_acc = (v_max * v_max - v0 * v0) / (2.0 * accel);
  const double d_dec = (v_max * v_max - v1 * v1) / (2.0 * accel);
  return (v_max - v0) / accel + (v_max - v1) / accel + (length_mm - d_acc - d_dec) / v_max;
}

SegmentLimits LimitsAlong(double ux, double uy, const MachineModel& m) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  SegmentLimits s{kInf, kInf};
  const double ax = std::abs(ux), ay = std::abs(uy);
  if (ax > 1e-12) {
    s.speed_mm_s = std::min(s.speed_mm_s, m.x.max_speed_mm_s / ax);
    s.accel_mm_s2 = std::min(s.accel_mm_s2, m.x.acceleration_mm_s2 / ax);
  }
  if (ay > 1e-12) {
    s.speed_mm_s = std::min(s.speed_mm_s, m.y.max_speed_mm_s / ay);
    s.accel_mm_s2 = std::min(s.accel_mm_s2, m.y.acceleration_mm_s2 / ay);
  }
  return s;
}

double PolylineSeconds(std::span<const XY> pts, double speed_mm_s, const MachineModel& m) {
  struct Seg {
    double len, ux, uy, v, a;
  };
  std::vector<Seg> segs;
  segs.reserve(pts.size());
  for (size_t i = 1; i < pts.size(); ++i) {
    const double dx = pts[i].x - pts[i - 1].x, dy = pts[i].y - pts[i - 1].y;
    const double l = std::hypot(dx, dy);
    if (l <= 0.0) continue;
    const SegmentLimits lim = LimitsAlong(dx / l, dy / l, m);
    segs.push_back({l, dx / l, dy / l, std::min(speed_mm_s, lim.speed_mm_s), lim.accel_mm_s2});
  }
  const size_t n = segs.size();
  if (n == 0) return 0.0;
  std::vector<double> vj(n + 1, 0.0);  // speed at each point; rest at both ends
  for (size_t i = 1; i < n; ++i) {
    const double vmax = std::min(segs[i - 1].v, segs[i].v);
    const double cos_turn = segs[i - 1].ux * segs[i].ux + segs[i - 1].uy * segs[i].uy;
    if (cos_turn > 0.999999) {
      vj[i] = vmax;
    } else if (cos_turn < -0.999999) {
      vj[i] = 0.0;
    } else {
      const double a = std::min(segs[i - 1].a, segs[i].a);
      const double sin_half = std::sqrt(std::max(0.0, (1.0 + cos_turn) / 2.0));
      const double v2 = a * m.junction_deviation_mm * sin_half / std::max(1e-9, 1.0 - sin_half);
      vj[i] = std::min(vmax, std::sqrt(v2));
    }
  }
  for (size_t i = n; i-- > 0;) {
    vj[i] = std::min(vj[i], std::sqrt(vj[i + 1] * vj[i + 1] + 2 * segs[i].a * segs[i].len));
  }
  for (size_t i = 0; i < n; ++i) {
    vj[i + 1] = std::min(vj[i + 1], std::sqrt(vj[i] * vj[i] + 2 * segs[i].a * segs[i].len));
  }
  double t = 0.0;
  for (size_t i = 0; i < n; ++i)
    t += TrapezoidSeconds(segs[i].len, vj[i], vj[i + 1], segs[i].v, segs[i].a);
  return t;
}

double PlatformSeconds(double dz_mm, const MachineModel& m) {
  return TrapezoidSeconds(std::abs(dz_mm), 0.0, 0.0, m.z.max_speed_mm_s, m.z.acceleration_mm_s2);
}

}  // namespace fdm::sim
