#include "fdm/pipeline/time_estimate.h"

#include <algorithm>
#include <cmath>

namespace fdm::pipeline {
namespace {

using hwlink::Command;

struct Vec {
  double x = 0.0, y = 0.0;
};

Vec MmOf(hwlink::PointUm p) { return {p.x * 1e-3, p.y * 1e-3}; }

// The motion of one polyline from rest to rest, corners at junction speeds.
double PolylineSeconds(const std::vector<Vec>& pts, double v_max, const MachineLimits& m) {
  const double a = m.xy_acceleration_mm_s2;
  std::vector<double> len, vj;  // segment lengths; junction speed limit at each point
  std::vector<Vec> dir;
  for (size_t i = 1; i < pts.size(); ++i) {
    const double dx = pts[i].x - pts[i - 1].x, dy = pts[i].y - pts[i - 1].y;
    const double l = std::hypot(dx, dy);
    if (l <= 0.0) continue;
    len.push_back(l);
    dir.push_back({dx / l, dy / l});
  }
  const size_t n = len.size();
  if (n == 0) return 0.0;
  vj.assign(n + 1, 0.0);  // rest at both ends
  for (size_t i = 1; i < n; ++i) {
    const double cos_turn = dir[i - 1].x * dir[i].x + dir[i - 1].y * dir[i].y;
    if (cos_turn > 0.999999) {
      vj[i] = v_max;
    } else if (cos_turn < -0.999999) {
      vj[i] = 0.0;
    } else {
      // sin of half the angle between the reversed incoming and the outgoing direction.
      const double sin_half = std::sqrt(std::max(0.0, (1.0 + cos_turn) / 2.0));
      const double v2 = a * m.junction_deviation_mm * sin_half / std::max(1e-9, 1.0 - sin_half);
      vj[i] = std::min(v_max, std::sqrt(v2));
    }
  }
  for (size_t i = n; i-- > 0;)
    vj[i] = std::min(vj[i], std::sqrt(vj[i + 1] * vj[i + 1] + 2 * a * len[i]));
  for (size_t i = 0; i < n; ++i)
    vj[i + 1] = std::min(vj[i + 1], std::sqrt(vj[i] * vj[i] + 2 * a * len[i]));
  double t = 0.0;
  for (size_t i = 0; i < n; ++i) t += TrapezoidSeconds(len[i], vj[i], vj[i + 1], v_max, a);
  return t;
}

}  // namespace

double TrapezoidSeconds(double length_mm, double v0, double v1, double v_max, double accel) {
  if (length_mm <= 0.0) return 0.0;
  const double peak2 = (2.0 * accel * length_mm + v0 * v0 + v1 * v1) / 2.0;
  if (peak2 <= v_max * v_max) {
    const double peak = std::sqrt(peak2);
    return (2.0 * peak - v0 - v1) / accel;
  }
  const double d_acc = (v_max * v_max - v0 * v0) / (2.0 * accel);
  const double d_dec = (v_max * v_max - v1 * v1) / (2.0 * accel);
  return (v_max - v0) / accel + (v_max - v1) / accel + (length_mm - d_acc - d_dec) / v_max;
}

TimeEstimate EstimateBuildTime(std::span<const Command> commands, const MachineLimits& m,
                               double head_speed_mm_s) {
  TimeEstimate e;
  double liquefier_c = m.ambient_c, chamber_c = m.ambient_c;
  bool have_z = false;
  uint32_t z_um = 0;
  Vec pos;
  std::vector<Vec> chain;  // the road being laid, over consecutive ROAD commands
  auto finish_chain = [&] {
    if (chain.size() > 1) e.deposition_s += PolylineSeconds(chain, head_speed_mm_s, m);
    chain.clear();
  };
  auto now = [&] {
    return e.heating_s + e.homing_s + e.deposition_s + e.travel_s + e.platform_s + e.dwell_s;
  };
  for (uint64_t i = 0; i < commands.size(); ++i) {
    const Command& c = commands[i];
    if (!std::holds_alternative<hwlink::Road>(c)) finish_chain();
    if (const auto* road = std::get_if<hwlink::Road>(&c)) {
      if (chain.empty()) chain.push_back(pos);
      for (const hwlink::PointUm& p : road->points) chain.push_back(MmOf(p));
      pos = chain.back();
    } else if (const auto* t = std::get_if<hwlink::Travel>(&c)) {
      const Vec to = MmOf(t->to);
      const double v = std::max(0.1, t->speed_dmm_s / 10.0);
      e.travel_s += TrapezoidSeconds(std::hypot(to.x - pos.x, to.y - pos.y), 0, 0, v,
                                     m.xy_acceleration_mm_s2);
      pos = to;
    } else if (const auto* z = std::get_if<hwlink::ZStep>(&c)) {
      if (have_z && z->z_um == z_um) continue;
      const double start = now();
      if (!e.steps.empty()) e.steps.back().seconds = start - e.steps.back().start_s;
      const double dz = have_z ? std::abs(static_cast<double>(z->z_um) - z_um) * 1e-3 : 0.0;
      const double platform =
          TrapezoidSeconds(dz, 0, 0, m.z_speed_mm_s, m.z_acceleration_mm_s2) + m.z_settle_s;
      e.platform_s += platform;
      e.steps.push_back({z->z_um, i, start, 0.0, platform});
      have_z = true;
      z_um = z->z_um;
    } else if (const auto* s = std::get_if<hwlink::SetTemperature>(&c)) {
      double& current = s->heater == hwlink::Heater::kLiquefier ? liquefier_c : chamber_c;
      const double rate = s->heater == hwlink::Heater::kLiquefier ? m.liquefier_heating_c_per_s
                                                                  : m.chamber_heating_c_per_s;
      const double target = s->target_decidegrees / 10.0;
      if (s->wait && target > current) e.heating_s += (target - current) / rate;
      current = target;
    } else if (std::holds_alternative<hwlink::Home>(c)) {
      e.homing_s += m.home_s;
      pos = {};
    } else if (const auto* d = std::get_if<hwlink::Dwell>(&c)) {
      e.dwell_s += d->ms / 1000.0;
    }
  }
  finish_chain();
  e.total_s = now();
  if (!e.steps.empty()) e.steps.back().seconds = e.total_s - e.steps.back().start_s;
  return e;
}

}  // namespace fdm::pipeline
