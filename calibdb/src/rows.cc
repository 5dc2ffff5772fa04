#include "rows.h"

#include <cmath>
#include <ctime>
#include <random>

#include <fmt/chrono.h>
#include <fmt/format.h>

namespace fdm::calibdb {

std::string FormatTime(std::chrono::system_clock::time_point t) {
  const std::time_t secs = std::chrono::system_clock::to_time_t(t);
  std::tm tm{};
  gmtime_r(&secs, &tm);
  return fmt::format("{:%Y-%m-%dT%H:%M:%SZ}", tm);
}

std::string NewUid() {
  std::random_device rd;
  std::string uid;
  for (int i = 0; i < 4; ++i) fmt::format_to(std::back_inserter(uid), "{:08x}", uint32_t{rd()});
  return uid;
}

bool Same(double a, double b) { return std::fabs(a - b) <= 1e-9 * std::max(1.0, std::fabs(a)); }

const std::string_view kMachineSelect =
    "SELECT id, name, model, envelope_x_mm, envelope_y_mm, envelope_z_mm, max_liquefier_c, "
    "max_chamber_c FROM machines ";

const std::string_view kNozzleSelect =
    "SELECT id, name, tip_diameter_mm, min_layer_mm, max_layer_mm, min_road_width_mm, "
    "max_road_width_mm FROM nozzles ";

const std::string_view kMaterialSelect = "SELECT id, name, description FROM materials ";

const std::string_view kProfileSelect =
    "SELECT p.id, p.name, p.liquefier_c, p.chamber_c, p.head_speed_mm_per_s, p.build_style, "
    "p.created_at, m.id, m.name, m.model, m.envelope_x_mm, m.envelope_y_mm, m.envelope_z_mm, "
    "m.max_liquefier_c, m.max_chamber_c, t.id, t.name, t.description, n.id, n.name, "
    "n.tip_diameter_mm, n.min_layer_mm, n.max_layer_mm, n.min_road_width_mm, "
    "n.max_road_width_mm FROM profiles p JOIN machines m ON m.id = p.machine_id "
    "JOIN materials t ON t.id = p.material_id JOIN nozzles n ON n.id = p.nozzle_id ";

const std::string_view kRunSelect =
    "SELECT r.id, r.uid, p.name, r.created_at, r.operator, r.liquefier_c, r.chamber_c, "
    "r.build_style, r.flow_setting, r.notes, "
    "(SELECT count(*) FROM measurements m WHERE m.run_id = r.id) "
    "FROM calibration_runs r JOIN profiles p ON p.id = r.profile_id ";

const std::string_view kMeasurementSelect =
    "SELECT m.id, m.run_id, m.layer_thickness_mm, m.flow_mm3_per_s, m.road_width_mm, "
    "m.position, m.z_mm, m.quality, m.measured_at, m.operator, w.withdrawn_at, w.operator, "
    "w.reason FROM measurements m "
    "LEFT JOIN measurement_withdrawals w ON w.measurement_id = m.id ";

Machine ReadMachine(const sql::Statement& s, int c) {
  Machine m;
  m.id = s.Int(c);
  m.name = s.Text(c + 1);
  m.model = s.Text(c + 2);
  m.envelope_x = Length::Mm(s.Double(c + 3));
  m.envelope_y = Length::Mm(s.Double(c + 4));
  m.envelope_z = Length::Mm(s.Double(c + 5));
  m.max_liquefier_c = s.Double(c + 6);
  m.max_chamber_c = s.Double(c + 7);
  return m;
}

Nozzle ReadNozzle(const sql::Statement& s, int c) {
  Nozzle n;
  n.id = s.Int(c);
  n.name = s.Text(c + 1);
  n.tip_diameter = Length::Mm(s.Double(c + 2));
  n.min_layer = Length::Mm(s.Double(c + 3));
  n.max_layer = Length::Mm(s.Double(c + 4));
  n.min_road_width = Length::Mm(s.Double(c + 5));
  n.max_road_width = Length::Mm(s.Double(c + 6));
  return n;
}

Material ReadMaterial(const sql::Statement& s) { return Material{s.Int(0), s.Text(1), s.Text(2)}; }

Result<Profile> ReadProfile(const sql::Statement& s) {
  Profile p;
  p.id = s.Int(0);
  p.name = s.Text(1);
  p.liquefier_c = s.Double(2);
  p.chamber_c = s.Double(3);
  p.head_speed_mm_per_s = s.Double(4);
  FDM_ASSIGN_OR_RETURN(p.style, StoredEnum(ParseBuildStyle, "profiles.build_style", s.Text(5)));
  p.created_at = s.Text(6);
  p.machine = ReadMachine(s, 7);
  p.material.id = s.Int(15);
  p.material.name = s.Text(16);
  p.material.description = s.Text(17);
  p.nozzle = ReadNozzle(s, 18);
  return p;
}

Result<CalibrationRun> ReadRun(const sql::Statement& s) {
  CalibrationRun r;
  r.id = s.Int(0);
  r.uid = s.Text(1);
  r.profile = s.Text(2);
  r.created_at = s.Text(3);
  r.operator_name = s.Text(4);
  r.parameters.liquefier_c = s.Double(5);
  r.parameters.chamber_c = s.Double(6);
  FDM_ASSIGN_OR_RETURN(r.parameters.style,
                       StoredEnum(ParseBuildStyle, "calibration_runs.build_style", s.Text(7)));
  FDM_ASSIGN_OR_RETURN(r.parameters.flow,
                       StoredEnum(ParseFlowSetting, "calibration_runs.flow_setting", s.Text(8)));
  r.notes = s.Text(9);
  r.measurements = s.Int(10);
  return r;
}

Measurement ReadMeasurement(const sql::Statement& s) {
  Measurement m;
  m.id = s.Int(0);
  m.run_id = s.Int(1);
  m.thickness = Length::Mm(s.Double(2));
  m.flow_mm3_per_s = s.Double(3);
  m.width = Length::Mm(s.Double(4));
  m.position = s.Text(5);
  if (!s.IsNull(6)) m.z = Length::Mm(s.Double(6));
  m.quality = s.Text(7);
  m.measured_at = s.Text(8);
  m.operator_name = s.Text(9);
  if (!s.IsNull(10)) m.withdrawal = Withdrawal{s.Text(10), s.Text(11), s.Text(12)};
  return m;
}

}  // namespace fdm::calibdb
