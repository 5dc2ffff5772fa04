#include "fdm/sim/machine.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <vector>

#include <fmt/format.h>

#include "fdm/sim/deposit.h"
#include "fdm/sim/material.h"
#include "fdm/sim/motion.h"

namespace fdm::sim {
namespace {

struct HeaterState {
  const HeaterModel* model = nullptr;
  double temperature_c = 0.0;
  double target_c = 0.0;  // 0: off
  bool failed = false;

  // Where the heater is heading: its target, or the ambient when off or failed.
  double Goal() const {
    if (failed || target_c <= model->ambient_c) return model->ambient_c;
    return target_c;
  }
  void Advance(double dt) {
    const double goal = Goal();
    temperature_c = goal + (temperature_c - goal) * std::exp(-dt / model->time_constant_s);
  }
};

std::string_view FaultKind(hwlink::FaultCode code) {
  switch (code) {
    case hwlink::FaultCode::kAxisLimit:
      return "axis-limit";
    case hwlink::FaultCode::kFilamentOut:
      return "filament-out";
    case hwlink::FaultCode::kHeaterFailure:
      return "heater";
    case hwlink::FaultCode::kInvalidCommand:
      return "invalid-command";
    default:
      return hwlink::FaultCodeName(code);
  }
}

std::string_view HeaterName(hwlink::Heater h) {
  return h == hwlink::Heater::kLiquefier ? "liquefier" : "chamber";
}

struct WidthSums {
  uint64_t roads = 0;
  double laid = 0.0, commanded = 0.0;
  double min = std::numeric_limits<double>::infinity(), max = 0.0;
};

}  // namespace

struct Machine::Impl {
  explicit Impl(const MachineModel& m) : model(m), deposit(m.deposit_cell_mm) {
    liquefier = {&model.liquefier, model.liquefier.ambient_c, 0.0, false};
    chamber = {&model.chamber, model.chamber.ambient_c, 0.0, false};
    filament_left_mm3 =
        model.filament_mm3 > 0.0 ? model.filament_mm3 : std::numeric_limits<double>::infinity();
  }

  MachineModel model;
  Deposit deposit;
  HeaterState liquefier, chamber;
  double now = 0.0;
  bool homed = false;
  double x = 0.0, y = 0.0, z = 0.0;
  double thickness = 0.0;  // of the last Z_STEP; 0 before the first
  bool building = false;
  bool dry = false;  // in a dry spell already counted
  double build_start = -1.0, build_end = -1.0;
  double filament_left_mm3 = 0.0;
  double last_laid_width = 0.0;  // of the last ROAD, for an underrun's blob
  BuildReport report;
  std::map<uint32_t, WidthSums> widths;
  std::vector<RoadMeasurement> measurements;

  HeaterState& HeaterOf(hwlink::Heater h) {
    return h == hwlink::Heater::kLiquefier ? liquefier : chamber;
  }

  void Advance(double dt) {
    if (!(dt > 0.0)) return;
    liquefier.Advance(dt);
    chamber.Advance(dt);
    now += dt;
  }

  Executed Fault(hwlink::FaultCode code, std::string message, double seconds = 0.0) {
    report.faults.push_back({now, std::string(FaultKind(code)), message, 0});
    return {seconds, code, std::move(message)};
  }

  std::optional<Executed> CheckXY(double px, double py, std::string_view what) {
    if (px < 0.0 || py < 0.0 || px > model.envelope_x_mm || py > model.envelope_y_mm) {
      return Fault(hwlink::FaultCode::kAxisLimit,
                   fmt::format("{} to ({:.3f}, {:.3f}) mm is outside the envelope of {} x {} mm",
                               what, px, py, model.envelope_x_mm, model.envelope_y_mm));
    }
    return std::nullopt;
  }

  std::optional<Executed> CheckHomed(std::string_view what) {
    if (homed) return std::nullopt;
    return Fault(hwlink::FaultCode::kAxisLimit,
                 fmt::format("{} before HOME: the axes' positions are not known", what));
  }

  Executed Do(const hwlink::Home&) {
    Advance(model.home_s);
    homed = true;
    x = y = z = 0.0;
    return {model.home_s, hwlink::FaultCode::kNone, {}};
  }

  Executed Do(const hwlink::SetTemperature& c) {
    HeaterState& h = HeaterOf(c.heater);
    h.target_c = c.target_decidegrees / 10.0;
    if (!c.wait) return {};
    const double goal = std::max(h.target_c, h.model->ambient_c);
    const double gap = std::abs(h.temperature_c - goal);
    if (gap <= h.model->tolerance_c) return {};
    if (h.failed) {
      return Fault(hwlink::FaultCode::kHeaterFailure,
                   fmt::format("the {} heater has failed: waiting for {:.1f} C at {:.1f} C",
                               HeaterName(c.heater), goal, h.temperature_c));
    }
    const double t = h.model->time_constant_s * std::log(gap / h.model->tolerance_c);
    Advance(t);
    return {t, hwlink::FaultCode::kNone, {}};
  }

  Executed Do(const hwlink::ZStep& c) {
    if (auto f = CheckHomed("Z_STEP")) return *f;
    const double nz = c.z_um * 1e-3;
    if (nz > model.envelope_z_mm) {
      return Fault(hwlink::FaultCode::kAxisLimit,
                   fmt::format("Z_STEP to z {:.3f} mm is above the envelope's {} mm", nz,
                               model.envelope_z_mm));
    }
    if (c.thickness_um == 0) {
      return Fault(hwlink::FaultCode::kInvalidCommand,
                   fmt::format("Z_STEP to z {:.3f} mm has thickness 0", nz));
    }
    double t = 0.0;
    if (nz != z) {
      t = PlatformSeconds(nz - z, model) + model.z_settle_s;
      ++report.z_steps;
    }
    Advance(t);
    z = nz;
    report.top_z_mm = std::max(report.top_z_mm, z);
    thickness = c.thickness_um * 1e-3;
    ++report.layers_by_thickness_um[c.thickness_um];
    if (build_start < 0.0) build_start = now - t;
    building = true;
    return {t, hwlink::FaultCode::kNone, {}};
  }

  Executed Do(const hwlink::Travel& c) {
    if (auto f = CheckHomed("TRAVEL")) return *f;
    const double tx = c.to.x * 1e-3, ty = c.to.y * 1e-3;
    if (auto f = CheckXY(tx, ty, "TRAVEL")) return *f;
    if (c.speed_dmm_s == 0) {
      return Fault(hwlink::FaultCode::kInvalidCommand, "TRAVEL at speed 0");
    }
    const XY pts[] = {{x, y}, {tx, ty}};
    const double t = PolylineSeconds(pts, c.speed_dmm_s / 10.0, model);
    report.travel_length_mm += std::hypot(tx - x, ty - y);
    x = tx;
    y = ty;
    Advance(t);
    return {t, hwlink::FaultCode::kNone, {}};
  }

  Executed Do(const hwlink::Road& c) {
    if (auto f = CheckHomed("ROAD")) return *f;
    for (const hwlink::PointUm& p : c.points) {
      if (auto f = CheckXY(p.x * 1e-3, p.y * 1e-3, "ROAD")) return *f;
    }
    if (thickness <= 0.0) {
      return Fault(hwlink::FaultCode::kInvalidCommand,
                   "ROAD before any Z_STEP: the layer thickness is not known");
    }
    const double w = c.width_um * 1e-3, q = c.flow_nl_s * 1e-3;
    const double v =
        model.road_speed_mm_s > 0.0 ? model.road_speed_mm_s : RoadHeadSpeedMmS(q, w, thickness);
    if (!(v > 0.0)) {
      return Fault(hwlink::FaultCode::kInvalidCommand,
                   fmt::format("ROAD of width {:.3f} mm and flow {:.3f} mm3/s at thickness "
                               "{:.3f} mm has no head speed (the width must exceed {:.3f} mm)",
                               w, q, thickness, kStadiumSides * thickness));
    }
    if (liquefier.failed) {
      return Fault(
          hwlink::FaultCode::kHeaterFailure,
          fmt::format("ROAD with the liquefier heater failed ({:.1f} C)", liquefier.temperature_c));
    }
    if (!(filament_left_mm3 > 0.0)) {
      return Fault(hwlink::FaultCode::kFilamentOut, "ROAD with no filament left");
    }
    std::vector<XY> pts;
    pts.reserve(c.points.size() + 1);
    pts.push_back({x, y});
    for (const hwlink::PointUm& p : c.points) pts.push_back({p.x * 1e-3, p.y * 1e-3});
    double length = 0.0;
    for (size_t i = 1; i < pts.size(); ++i) {
      length += std::hypot(pts[i].x - pts[i - 1].x, pts[i].y - pts[i - 1].y);
    }
    const double volume_per_mm = q / v;  // the flow follows the head when it is slowed
    report.commanded_volume_mm3 += volume_per_mm * length;
    // Where the filament runs out, the road stops.
    bool runs_out = false;
    if (volume_per_mm * length > filament_left_mm3) {
      runs_out = true;
      double budget = filament_left_mm3 / volume_per_mm;
      size_t k = 1;
      for (; k < pts.size(); ++k) {
        const double l = std::hypot(pts[k].x - pts[k - 1].x, pts[k].y - pts[k - 1].y);
        if (l >= budget) {
          const double f = l > 0 ? budget / l : 0.0;
          pts[k] = {pts[k - 1].x + f * (pts[k].x - pts[k - 1].x),
                    pts[k - 1].y + f * (pts[k].y - pts[k - 1].y)};
          break;
        }
        budget -= l;
      }
      pts.resize(std::min(k + 1, pts.size()));
      length = filament_left_mm3 / volume_per_mm;
    }
    const double laid = LaidWidthMm(model.material, q, thickness, v, liquefier.temperature_c,
                                    chamber.temperature_c);
    const double t = PolylineSeconds(pts, v, model);
    bool slowed = false;
    for (size_t i = 1; i < pts.size(); ++i) {
      const double dx = pts[i].x - pts[i - 1].x, dy = pts[i].y - pts[i - 1].y;
      const double l = std::hypot(dx, dy);
      if (l > 0 && LimitsAlong(dx / l, dy / l, model).speed_mm_s < v) slowed = true;
      deposit.AddSegment(pts[i - 1].x, pts[i - 1].y, pts[i].x, pts[i].y, laid, z, thickness);
    }
    if (pts.size() == 1) deposit.AddSegment(x, y, x, y, laid, z, thickness);
    measurements.push_back({report.z_steps, thickness, w, q, v, laid, length, z});
    const uint32_t h_um = static_cast<uint32_t>(std::lround(thickness * 1000.0));
    WidthSums& s = widths[h_um];
    ++s.roads;
    s.laid += laid;
    s.commanded += w;
    s.min = std::min(s.min, laid);
    s.max = std::max(s.max, laid);
    ++report.roads_laid;
    last_laid_width = laid;
    if (slowed) ++report.roads_slowed;
    report.road_length_mm += length;
    const double extruded = volume_per_mm * length;
    report.extruded_volume_mm3 += extruded;
    filament_left_mm3 -= extruded;
    x = pts.back().x;
    y = pts.back().y;
    Advance(t);
    if (runs_out) {
      filament_left_mm3 = 0.0;
      return Fault(hwlink::FaultCode::kFilamentOut,
                   fmt::format("the filament ran out at ({:.3f}, {:.3f}) mm, z {:.3f} mm", x, y, z),
                   t);
    }
    return {t, hwlink::FaultCode::kNone, {}};
  }

  Executed Do(const hwlink::Dwell& c) {
    const double t = c.ms * 1e-3;
    Advance(t);
    return {t, hwlink::FaultCode::kNone, {}};
  }

  Executed Do(const hwlink::End&) {
    liquefier.target_c = 0.0;
    chamber.target_c = 0.0;
    if (building || build_start >= 0.0) build_end = now;
    building = false;
    report.completed = true;
    return {};
  }
};

Machine::Machine(const MachineModel& model) : impl_(std::make_unique<Impl>(model)) {}
Machine::~Machine() = default;

Executed Machine::Execute(const hwlink::Command& command) {
  impl_->dry = false;
  Executed e = std::visit([&](const auto& c) { return impl_->Do(c); }, command);
  if (e.fault == hwlink::FaultCode::kNone) ++impl_->report.commands_executed;
  return e;
}

void Machine::Idle(double seconds, bool starved) {
  Impl& m = *impl_;
  if (starved && m.building && !m.dry) {
    m.report.underruns.push_back({m.now, m.report.z_steps, m.x, m.y, m.z});
    m.dry = true;
    // The tip stood still on the part with material in it: a blob half again as wide as the
    // last road, one layer thick.
    if (m.last_laid_width > 0.0 && m.thickness > 0.0) {
      m.deposit.AddSegment(m.x, m.y, m.x, m.y, 1.5 * m.last_laid_width, m.z, m.thickness);
    }
  }
  m.Advance(seconds);
}

void Machine::PowerLoss() {
  Impl& m = *impl_;
  m.liquefier.target_c = 0.0;
  m.chamber.target_c = 0.0;
  m.homed = false;
  m.report.faults.push_back({m.now, "power-loss", "power lost: heaters off, homing lost", 0});
}

void Machine::RunOutOfFilament(double after_mm3) {
  impl_->filament_left_mm3 = std::max(0.0, after_mm3);
}

void Machine::FailHeater(hwlink::Heater heater) {
  impl_->HeaterOf(heater).failed = true;
  impl_->report.faults.push_back(
      {impl_->now, "heater", fmt::format("the {} heater failed", HeaterName(heater)), 0});
}

void Machine::RepairHeaters() {
  for (hwlink::Heater h : {hwlink::Heater::kLiquefier, hwlink::Heater::kChamber}) {
    impl_->HeaterOf(h).failed = false;
  }
}

double Machine::now_s() const { return impl_->now; }
bool Machine::building() const { return impl_->building; }
int16_t Machine::liquefier_decidegrees() const {
  return static_cast<int16_t>(std::lround(impl_->liquefier.temperature_c * 10.0));
}
int16_t Machine::chamber_decidegrees() const {
  return static_cast<int16_t>(std::lround(impl_->chamber.temperature_c * 10.0));
}

BuildReport Machine::Report() const {
  const Impl& m = *impl_;
  BuildReport r = m.report;
  r.total_time_s = m.now;
  if (m.build_start >= 0.0)
    r.build_time_s = (m.build_end >= 0.0 ? m.build_end : m.now) - m.build_start;
  for (const auto& [h, s] : m.widths) {
    r.widths_by_thickness_um[h] = {s.roads, s.laid / s.roads, s.min, s.max, s.commanded / s.roads};
  }
  r.deposited_volume_mm3 = m.deposit.VolumeMm3();
  r.deposit_cell_mm = m.deposit.cell_mm();
  r.deposit_tiles = m.deposit.tiles();
  r.deposit_bytes = m.deposit.MemoryBytes();
  r.liquefier_c = m.liquefier.temperature_c;
  r.chamber_c = m.chamber.temperature_c;
  return r;
}

const Deposit& Machine::deposit() const { return impl_->deposit; }
const std::vector<RoadMeasurement>& Machine::measurements() const { return impl_->measurements; }
const MachineModel& Machine::model() const { return impl_->model; }
void Machine::SetRoadSpeed(double mm_s) { impl_->model.road_speed_mm_s = std::max(0.0, mm_s); }

}  // namespace fdm::sim
