// MachineModel: the settings of a simulated machine, with the FDM 1600's defaults. Lengths in
// millimetres, speeds in mm/s, accelerations in mm/s^2, temperatures in degrees Celsius, time
// constants in seconds. sim_config.h reads them from flags and from the documented config file.
//
// The material coefficients are the simulator's own hidden truth about how wide a road comes
// out; they are deliberately not calibdb's defaults, so a build planned with uncalibrated tables
// misses its widths and calibration on the simulator pays off.
//
// Thread-safety: a value type.
#pragma once

#include <span>
#include <string_view>

#include "fdm/common/status.h"

namespace fdm::sim {

struct AxisLimits {
  double max_speed_mm_s = 0.0;
  double acceleration_mm_s2 = 0.0;
};

struct HeaterModel {
  double ambient_c = 25.0;
  double time_constant_s = 60.0;  // first-order: dT/dt = (target - T) / tau
  double tolerance_c = 2.0;       // a `wait` ends within this of the target
};

// How wide a road comes out (material.h has the formula). With Q the flow, h the thickness and
// v the head speed, the laid width is
//   w = (Q / (h v)) (k0 + k1 h) f_liq f_ch + c1 h,
//   f_liq = 1 - liquefier_narrowing_per_c_mm (T_liq - nominal_liquefier_c) h
//   f_ch  = 1 + chamber_widening_per_c (nominal_chamber_c - T_ch)
// calibdb's default surface is k0 = 1, k1 = 0, c1 = 1 - pi/4 at every temperature.
struct MaterialModel {
  double nominal_liquefier_c = 270.0;
  double nominal_chamber_c = 70.0;
  double k0 = 0.0;                            // set in machine_model.cc; hidden coefficients
  double k1_per_mm = 0.0;                     // thicker layers come out wider
  double c1 = 0.0;                            // the bead's rounded sides
  double liquefier_narrowing_per_c_mm = 0.0;  // a hotter liquefier narrows thick layers' roads
  double chamber_widening_per_c = 0.0;        // a cooler chamber widens roads
};

struct MachineModel {
  double envelope_x_mm = 254.0, envelope_y_mm = 254.0, envelope_z_mm = 254.0;  // 10 x 10 x 10 in
  AxisLimits x{}, y{}, z{};
  double junction_deviation_mm = 0.02;  // corner speed inside a ROAD (motion.h)
  // Every ROAD's head speed: a machine setting, as on an FDM 1600, which must be the head speed
  // of the profile the program was planned with (docs/PROGRAM.md); the flow then decides how wide
  // the road comes out. Default 0.8 in/s, the built-in profiles'. 0: derive each road's speed
  // from its commanded width and flow instead (material.h), for programs of unknown profile.
  double road_speed_mm_s = 20.32;
  double z_settle_s = 0.5;  // after each platform move
  double home_s = 15.0;     // HOME, whatever the axes
  HeaterModel liquefier{}, chamber{};
  MaterialModel material{};
  double filament_mm3 = 0.0;      // filament on the spool at power-up; 0: unlimited
  double deposit_cell_mm = 0.05;  // xy resolution of the deposit's column model
  // Defaults of an FDM 1600 (machine_model.cc).
  static MachineModel Fdm1600();
};

// One number of the model as the config file and the flags name it: every key ends in its unit.
// `ref` reaches the field; `min` and `max` are the values Validate accepts.
struct ModelField {
  std::string_view key;  // "x_max_speed_mm_s"
  std::string_view help;
  double min = 0.0;
  double max = 0.0;
  double& (*ref)(MachineModel&) = nullptr;
};
// Every field, in the order the documentation lists them.
std::span<const ModelField> ModelFields();

// InvalidArgument naming the field (as the config file spells it), its value, unit and range.
Status Validate(const MachineModel& model);

}  // namespace fdm::sim
