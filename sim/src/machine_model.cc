#include "fdm/sim/machine_model.h"

#include <array>
#include <cmath>

#include <fmt/format.h>

namespace fdm::sim {

MachineModel MachineModel::Fdm1600() {
  MachineModel m;
  m.x = {254.0, 2540.0};  // 10 in/s, 100 in/s^2
  m.y = {254.0, 2540.0};
  m.z = {5.0, 50.0};  // the platform
  m.liquefier = {25.0, 60.0, 2.0};
  m.chamber = {25.0, 600.0, 2.0};
  // The truth about P400 through a T12 tip, which calibdb's defaults (k0 1, k1 0, c1 0.2146, no
  // temperature terms) miss by -0.3 % at 0.127 mm layers up to +4.7 % at 0.381 mm.
  m.material.k0 = 0.975;
  m.material.k1_per_mm = 0.2;
  m.material.c1 = 0.2;
  m.material.liquefier_narrowing_per_c_mm = 0.003;  // 10 C hotter: 0.76 % narrower at 0.254 mm
  m.material.chamber_widening_per_c = 0.001;        // 10 C cooler: 1 % wider
  return m;
}

namespace {

#define FDM_SIM_FIELD(key, min, max, help, member)                           \
  ModelField {                                                               \
    key, help, min, max, [](MachineModel& m) -> double& { return m.member; } \
  }

const std::array kFields = {
    FDM_SIM_FIELD("envelope_x_mm", 1.0, 10000.0, "build envelope along x", envelope_x_mm),
    FDM_SIM_FIELD("envelope_y_mm", 1.0, 10000.0, "build envelope along y", envelope_y_mm),
    FDM_SIM_FIELD("envelope_z_mm", 1.0, 10000.0, "build envelope along z", envelope_z_mm),
    FDM_SIM_FIELD("x_max_speed_mm_s", 0.1, 10000.0, "head speed limit along x", x.max_speed_mm_s),
    FDM_SIM_FIELD("x_acceleration_mm_s2", 1.0, 1e6, "head acceleration along x",
                  x.acceleration_mm_s2),
    FDM_SIM_FIELD("y_max_speed_mm_s", 0.1, 10000.0, "head speed limit along y", y.max_speed_mm_s),
    FDM_SIM_FIELD("y_acceleration_mm_s2", 1.0, 1e6, "head acceleration along y",
                  y.acceleration_mm_s2),
    FDM_SIM_FIELD("z_max_speed_mm_s", 0.01, 1000.0, "platform speed limit", z.max_speed_mm_s),
    FDM_SIM_FIELD("z_acceleration_mm_s2", 0.1, 1e5, "platform acceleration", z.acceleration_mm_s2),
    FDM_SIM_FIELD("junction_deviation_mm", 0.0, 10.0, "corner speed rule inside a road",
                  junction_deviation_mm),
    FDM_SIM_FIELD("road_speed_mm_s", 0.0, 10000.0,
                  "every road's head speed, the profile's (0: from each road's width and flow)",
                  road_speed_mm_s),
    FDM_SIM_FIELD("z_settle_s", 0.0, 60.0, "settling after each platform move", z_settle_s),
    FDM_SIM_FIELD("home_s", 0.0, 3600.0, "time HOME takes", home_s),
    FDM_SIM_FIELD("liquefier_ambient_c", -50.0, 100.0, "liquefier temperature at power-up",
                  liquefier.ambient_c),
    FDM_SIM_FIELD("liquefier_time_constant_s", 0.1, 1e5, "liquefier first-order time constant",
                  liquefier.time_constant_s),
    FDM_SIM_FIELD("liquefier_tolerance_c", 0.01, 100.0, "a liquefier wait ends this close",
                  liquefier.tolerance_c),
    FDM_SIM_FIELD("chamber_ambient_c", -50.0, 100.0, "chamber temperature at power-up",
                  chamber.ambient_c),
    FDM_SIM_FIELD("chamber_time_constant_s", 0.1, 1e6, "chamber first-order time constant",
                  chamber.time_constant_s),
    FDM_SIM_FIELD("chamber_tolerance_c", 0.01, 100.0, "a chamber wait ends this close",
                  chamber.tolerance_c),
    FDM_SIM_FIELD("material_nominal_liquefier_c", 0.0, 500.0,
                  "liquefier temperature of no correction", material.nominal_liquefier_c),
    FDM_SIM_FIELD("material_nominal_chamber_c", 0.0, 300.0, "chamber temperature of no correction",
                  material.nominal_chamber_c),
    FDM_SIM_FIELD("material_k0", 0.5, 2.0, "width model: volume term factor", material.k0),
    FDM_SIM_FIELD("material_k1_per_mm", -5.0, 5.0, "width model: volume term per mm of thickness",
                  material.k1_per_mm),
    FDM_SIM_FIELD("material_c1", -1.0, 1.0, "width model: rounded sides, times the thickness",
                  material.c1),
    FDM_SIM_FIELD("material_liquefier_narrowing_per_c_mm", -0.1, 0.1,
                  "width model: narrowing per C hotter per mm of thickness",
                  material.liquefier_narrowing_per_c_mm),
    FDM_SIM_FIELD("material_chamber_widening_per_c", -0.1, 0.1,
                  "width model: widening per C cooler chamber", material.chamber_widening_per_c),
    FDM_SIM_FIELD("filament_mm3", 0.0, 1e12, "filament on the spool, 0 for unlimited",
                  filament_mm3),
    FDM_SIM_FIELD("deposit_cell_mm", 0.02, 1.0, "xy resolution of the deposit", deposit_cell_mm),
};

#undef FDM_SIM_FIELD

}  // namespace

std::span<const ModelField> ModelFields() { return kFields; }

Status Validate(const MachineModel& model) {
  MachineModel copy = model;
  for (const ModelField& f : kFields) {
    const double v = f.ref(copy);
    if (!std::isfinite(v) || v < f.min || v > f.max) {
      return Status::InvalidArgument(
          fmt::format("machine.{} is {}, outside [{}, {}] ({})", f.key, v, f.min, f.max, f.help));
    }
  }
  return Status::Ok();
}

}  // namespace fdm::sim
