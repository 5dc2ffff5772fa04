#include "fdm/sim/build_report.h"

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
