#include "fdm/pipeline/gcode_writer.h"

#include <fmt/format.h>

#include <cmath>
#include <iterator>
#include <numbers>

#include "fdm/pipeline/program_builder.h"

namespace fdm::pipeline {
namespace {

std::string_view TypeName(roads::RoadKind k) {
  switch (k) {
    case roads::RoadKind::kPerimeter:
      return "External perimeter";
    case roads::RoadKind::kFill:
      return "Solid infill";
    case roads::RoadKind::kGapFill:
      return "Gap fill";
  }
  return "Solid infill";
}

double Mm(int32_t um) { return um * 1e-3; }

}  // namespace

std::string GcodeFromProgram(std::span<const hwlink::Command> commands,
                             std::span<const roads::RoadKind> kinds, const BuildProfile& profile,
                             double head_speed_mm_s, std::string_view title) {
  std::string out;
  auto put = std::back_inserter(out);
  const double d = profile.filament_diameter.mm();
  const double filament_mm2 = std::numbers::pi * d * d / 4.0;
  fmt::format_to(put, "; {}\n; machine {}, profile {}, calibration {}\n", title, profile.machine,
                 profile.name, profile.calibration);
  fmt::format_to(put, "; filament diameter {:.3f} mm, head speed {:.2f} mm/s\n", d,
                 head_speed_mm_s);
  out += "G21 ; millimetres\nG90 ; absolute X, Y, Z\nM83 ; relative E\n";
  const double road_f = head_speed_mm_s * 60.0;
  hwlink::PointUm pos{0, 0};
  bool have_z = false;
  uint32_t z_um = 0;
  int layer = 0;
  int last_width = -1;
  int last_kind = -1;
  for (size_t i = 0; i < commands.size(); ++i) {
    const hwlink::Command& c = commands[i];
    if (const auto* road = std::get_if<hwlink::Road>(&c)) {
      const int kind = kinds.empty() ? -1 : static_cast<int>(kinds[i]);
      if (kind != last_kind && kind >= 0) {
        fmt::format_to(put, ";TYPE:{}\n", TypeName(static_cast<roads::RoadKind>(kind)));
        last_kind = kind;
      }
      if (road->width_um != last_width) {
        fmt::format_to(put, ";WIDTH:{:.3f}\n", road->width_um * 1e-3);
        last_width = road->width_um;
      }
      bool first = true;
      for (const hwlink::PointUm& p : road->points) {
        const hwlink::Road one{road->width_um, road->flow_nl_s, {p}};
        const double e = RoadVolumeMm3(one, pos, head_speed_mm_s) / filament_mm2;
        if (first) {
          fmt::format_to(put, "G1 X{:.3f} Y{:.3f} E{:.5f} F{:.0f}\n", Mm(p.x), Mm(p.y), e, road_f);
          first = false;
        } else {
          fmt::format_to(put, "G1 X{:.3f} Y{:.3f} E{:.5f}\n", Mm(p.x), Mm(p.y), e);
        }
        pos = p;
      }
    } else if (const auto* t = std::get_if<hwlink::Travel>(&c)) {
      fmt::format_to(put, "G0 X{:.3f} Y{:.3f} F{:.0f}\n", Mm(t->to.x), Mm(t->to.y),
                     t->speed_dmm_s * 6.0);
      pos = t->to;
    } else if (const auto* z = std::get_if<hwlink::ZStep>(&c)) {
      if (!have_z || z->z_um != z_um) {
        fmt::format_to(put, ";LAYER_CHANGE\n;Z:{:.3f}\n;LAYER:{}\n", z->z_um * 1e-3, layer++);
        fmt::format_to(put, ";HEIGHT:{:.4f}\n", z->thickness_um * 1e-3);
        fmt::format_to(put, "G1 Z{:.3f} F{:.0f}\n", z->z_um * 1e-3,
                       profile.limits.z_speed_mm_s * 60.0);
        have_z = true;
        z_um = z->z_um;
      } else {
        fmt::format_to(put, ";HEIGHT:{:.4f}\n", z->thickness_um * 1e-3);
      }
      last_kind = -1;
    } else if (const auto* s = std::get_if<hwlink::SetTemperature>(&c)) {
      const bool liquefier = s->heater == hwlink::Heater::kLiquefier;
      fmt::format_to(put, "{} S{:.1f}\n",
                     liquefier ? (s->wait ? "M109" : "M104") : (s->wait ? "M191" : "M141"),
                     s->target_decidegrees / 10.0);
    } else if (std::holds_alternative<hwlink::Home>(c)) {
      out += "G28 ; home\n";
      pos = {0, 0};
    } else if (const auto* w = std::get_if<hwlink::Dwell>(&c)) {
      fmt::format_to(put, "G4 P{}\n", w->ms);
    } else if (std::holds_alternative<hwlink::End>(c)) {
      out += "M104 S0\nM141 S0\nM84 ; end\n";
    }
  }
  return out;
}

}  // namespace fdm::pipeline
