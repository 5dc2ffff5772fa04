#include "fdm/sim/build_report.h"

#include <iterator>

#include <fmt/format.h>

#include <nlohmann/json.hpp>

namespace fdm::sim {

std::string BuildReportJson(const BuildReport& r) {
  using nlohmann::json;
  json j;
  j["completed"] = r.completed;
  j["commands_executed"] = r.commands_executed;
  j["last_executed_index"] = r.last_executed_index;
  j["build_time_s"] = r.build_time_s;
  j["total_time_s"] = r.total_time_s;
  j["z_steps"] = r.z_steps;
  j["top_z_mm"] = r.top_z_mm;
  j["roads_laid"] = r.roads_laid;
  j["roads_slowed"] = r.roads_slowed;
  j["road_length_mm"] = r.road_length_mm;
  j["travel_length_mm"] = r.travel_length_mm;
  j["extruded_volume_mm3"] = r.extruded_volume_mm3;
  j["commanded_volume_mm3"] = r.commanded_volume_mm3;
  j["deposited_volume_mm3"] = r.deposited_volume_mm3;
  j["deposit"] = {{"cell_mm", r.deposit_cell_mm},
                  {"tiles", r.deposit_tiles},
                  {"memory_bytes", r.deposit_bytes}};
  j["liquefier_c"] = r.liquefier_c;
  j["chamber_c"] = r.chamber_c;
  json layers = json::array();
  for (const auto& [h, n] : r.layers_by_thickness_um) {
    layers.push_back({{"thickness_mm", h * 1e-3}, {"layers", n}});
  }
  j["layers_by_thickness"] = layers;
  json widths = json::array();
  for (const auto& [h, w] : r.widths_by_thickness_um) {
    widths.push_back({{"thickness_mm", h * 1e-3},
                      {"roads", w.roads},
                      {"mean_laid_width_mm", w.mean_width_mm},
                      {"min_laid_width_mm", w.min_width_mm},
                      {"max_laid_width_mm", w.max_width_mm},
                      {"mean_commanded_width_mm", w.commanded_mean_width_mm}});
  }
  j["widths_by_thickness"] = widths;
  json underruns = json::array();
  for (const Underrun& u : r.underruns) {
    underruns.push_back({{"at_s", u.at_s},
                         {"z_step", u.z_step},
                         {"x_mm", u.x_mm},
                         {"y_mm", u.y_mm},
                         {"z_mm", u.z_mm}});
  }
  j["underruns"] = underruns;
  json faults = json::array();
  for (const FaultRecord& f : r.faults) {
    faults.push_back({{"at_s", f.at_s},
                      {"kind", f.kind},
                      {"message", f.message},
                      {"command_index", f.command_index}});
  }
  j["faults"] = faults;
  j["link"] = {{"frames_received", r.link.frames_received},
               {"crc_errors", r.link.crc_errors},
               {"retransmissions_seen", r.link.retransmissions_seen},
               {"naks_sent", r.link.naks_sent},
               {"disconnects", r.link.disconnects}};
  return j.dump(2, ' ', false, json::error_handler_t::replace);
}

}  // namespace fdm::sim

namespace fdm::sim {

std::string BuildReportText(const BuildReport& r) {
  std::string s;
  auto out = std::back_inserter(s);
  fmt::format_to(out, "build {}: {} commands, {} z steps to z {:.3f} mm\n",
                 r.completed ? "completed" : "not completed", r.commands_executed, r.z_steps,
                 r.top_z_mm);
  fmt::format_to(out, "simulated time     {:12.1f} s building, {:.1f} s since power-up\n",
                 r.build_time_s, r.total_time_s);
  fmt::format_to(out,
                 "roads              {:12} ({:.1f} mm), travel {:.1f} mm, {} slowed by an axis\n",
                 r.roads_laid, r.road_length_mm, r.travel_length_mm, r.roads_slowed);
  fmt::format_to(out, "volume             {:12.3f} mm3 deposited (column model, {:.3f} mm cells)\n",
                 r.deposited_volume_mm3, r.deposit_cell_mm);
  fmt::format_to(out, "                   {:12.3f} mm3 extruded, {:.3f} mm3 commanded\n",
                 r.extruded_volume_mm3, r.commanded_volume_mm3);
  fmt::format_to(out, "deposit memory     {:12.1f} MiB in {} tiles\n", r.deposit_bytes / 1048576.0,
                 r.deposit_tiles);
  if (!r.layers_by_thickness_um.empty()) {
    fmt::format_to(out, "\n{:>14} {:>8} {:>8} {:>14} {:>12} {:>12}\n", "thickness mm", "layers",
                   "roads", "commanded mm", "laid mm", "laid range");
    for (const auto& [h, n] : r.layers_by_thickness_um) {
      const auto w = r.widths_by_thickness_um.find(h);
      if (w == r.widths_by_thickness_um.end()) {
        fmt::format_to(out, "{:14.4f} {:8} {:8}\n", h * 1e-3, n, 0);
        continue;
      }
      fmt::format_to(out, "{:14.4f} {:8} {:8} {:14.4f} {:12.4f} {:5.3f}-{:5.3f}\n", h * 1e-3, n,
                     w->second.roads, w->second.commanded_mean_width_mm, w->second.mean_width_mm,
                     w->second.min_width_mm, w->second.max_width_mm);
    }
  }
  fmt::format_to(out, "\nunderruns          {:12}\n", r.underruns.size());
  for (const Underrun& u : r.underruns) {
    fmt::format_to(out, "  at {:.3f} s, z step {}, ({:.3f}, {:.3f}, {:.3f}) mm\n", u.at_s, u.z_step,
                   u.x_mm, u.y_mm, u.z_mm);
  }
  fmt::format_to(out, "faults             {:12}\n", r.faults.size());
  for (const FaultRecord& f : r.faults) {
    fmt::format_to(out, "  at {:.3f} s, {}: {}\n", f.at_s, f.kind, f.message);
  }
  return s;
}

std::string MeasurementsCsv(const std::vector<RoadMeasurement>& ms) {
  std::string s =
      "z_step,thickness_mm,commanded_width_mm,flow_mm3_s,head_speed_mm_s,laid_width_mm,"
      "length_mm\n";
  for (const RoadMeasurement& m : ms) {
    fmt::format_to(std::back_inserter(s), "{},{:.4f},{:.4f},{:.4f},{:.4f},{:.5f},{:.4f}\n",
                   m.z_step, m.thickness_mm, m.commanded_width_mm, m.flow_mm3_s, m.head_speed_mm_s,
                   m.laid_width_mm, m.length_mm);
  }
  return s;
}

}  // namespace fdm::sim
