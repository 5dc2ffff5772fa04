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

struct MaterialModel {
  // Road width laid, as a function of flow Q, layer thickness h and head speed v: the volume
  // balance Q = v * A(w, h) of a rounded road, bent by the liquefier and chamber temperatures
  // (a hotter liquefier narrows thick layers' roads, a cooler chamber widens them).
  double nominal_liquefier_c = 270.0;
  double nominal_chamber_c = 70.0;
  double liquefier_narrowing_per_c = 0.0;  // set in machine_model.cc; hidden coefficients
  double chamber_widening_per_c = 0.0;
  double spread = 0.0;                     // extra width from the bead's squash
};

struct MachineModel {
  double envelope_x_mm = 254.0, envelope_y_mm = 254.0, envelope_z_mm = 254.0;  // 10 x 10 x 10 in
  AxisLimits x{}, y{}, z{};
  HeaterModel liquefier{}, chamber{};
  MaterialModel material{};
  double filament_mm3 = 0.0;        // 0: unlimited
  double deposit_cell_mm = 0.05;    // xy resolution of the deposit's height field
  // Defaults of an FDM 1600 (machine_model.cc).
  static MachineModel Fdm1600();
};

}  // namespace fdm::sim
