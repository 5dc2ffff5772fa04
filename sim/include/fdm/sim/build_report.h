// BuildReport: what the simulated machine built and went through, as the simulator reports it at
// the end of a build and on request (JSON, docs/SIMULATOR.md). Lengths in millimetres, volumes in
// cubic millimetres, times in simulated seconds; every JSON key names its unit.
//
// Thread-safety: a value type.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace fdm::sim {

// The queue ran dry while building.
struct Underrun {
  double at_s = 0.0;    // simulated time
  uint32_t z_step = 0;  // how many Z_STEPs had been executed
  double x_mm = 0.0, y_mm = 0.0, z_mm = 0.0;
};

// A fault the machine raised or had injected.
struct FaultRecord {
  double at_s = 0.0;
  std::string kind;  // "filament-out", "heater", "power-loss", "axis-limit", "disconnect", ...
  std::string message;
  uint64_t command_index = 0;  // the executing command, where the caller knows it
};

// Road widths laid at one layer thickness.
struct WidthStats {
  uint64_t roads = 0;
  double mean_width_mm = 0.0;
  double min_width_mm = 0.0;
  double max_width_mm = 0.0;
  double commanded_mean_width_mm = 0.0;  // the widths the program asked for
};

// What the link saw; filled in by the serve loop (zero in offline replay).
struct LinkCounters {
  uint64_t frames_received = 0;
  uint64_t crc_errors = 0;
  uint64_t retransmissions_seen = 0;  // DATA frames that arrived a second time
  uint64_t naks_sent = 0;
  uint64_t disconnects = 0;
};

// One road as laid: what a calibration measures on the built part.
struct RoadMeasurement {
  uint32_t z_step = 0;        // the machine z step it was laid in (1 is the first)
  double thickness_mm = 0.0;  // the layer's
  double commanded_width_mm = 0.0;
  double flow_mm3_s = 0.0;       // as commanded
  double head_speed_mm_s = 0.0;  // as moved (material.h)
  double laid_width_mm = 0.0;    // the material model's answer
  double length_mm = 0.0;
  double z_mm = 0.0;  // the top of its layer
};

struct BuildReport {
  uint64_t commands_executed = 0;
  int64_t last_executed_index = -1;  // -1 before the first; filled by whoever knows indices
  double build_time_s = 0.0;         // simulated, from the first Z_STEP to END (or now)
  double total_time_s = 0.0;         // simulated, since power-up
  uint32_t z_steps = 0;
  std::vector<Underrun> underruns;
  std::vector<FaultRecord> faults;
  LinkCounters link;
  // Layers deposited per region thickness, keyed by thickness in micrometres.
  std::map<uint32_t, uint64_t> layers_by_thickness_um;
  std::map<uint32_t, WidthStats> widths_by_thickness_um;
  uint64_t roads_laid = 0;    // ROAD commands that laid material
  uint64_t roads_slowed = 0;  // ROADs whose head speed exceeded an axis limit
  double road_length_mm = 0.0;
  double travel_length_mm = 0.0;
  double extruded_volume_mm3 = 0.0;   // material that left the tip
  double commanded_volume_mm3 = 0.0;  // what the roads' flows asked for (a faulted road whole)
  double deposited_volume_mm3 = 0.0;  // the deposit's column model: the volume it fills
  double deposit_cell_mm = 0.0;
  uint64_t deposit_tiles = 0;
  uint64_t deposit_bytes = 0;
  double top_z_mm = 0.0;     // the highest Z_STEP executed
  double liquefier_c = 0.0;  // temperatures now
  double chamber_c = 0.0;
  bool completed = false;  // END was executed
};

// The report as one JSON object (docs/SIMULATOR.md gives the keys).
std::string BuildReportJson(const BuildReport& report);
// The report as lines of text for a terminal: times, volumes, layers and widths per thickness,
// underruns and faults.
std::string BuildReportText(const BuildReport& report);
// The measurements as CSV, one road a line, a header naming each column's unit.
std::string MeasurementsCsv(const std::vector<RoadMeasurement>& measurements);

}  // namespace fdm::sim
