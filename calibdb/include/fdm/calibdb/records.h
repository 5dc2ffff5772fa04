// What the calibration database holds, as value types: machines, materials, nozzles, profiles,
// calibration runs, measurements, fits (sets of flow curves fitted together) and the audit log.
// Lengths are Length (millimetres inside); temperatures degrees Celsius; speeds mm/s; flows
// mm^3/s. Times are UTC, ISO 8601 ("2026-12-13T12:56:08Z").
//
// Thread-safety: plain value types.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "fdm/calibdb/fitting.h"
#include "fdm/calibdb/flow_curve.h"
#include "fdm/calibdb/parameter_set.h"
#include "fdm/common/units.h"

namespace fdm::calibdb {

struct Machine {
  int64_t id = 0;
  std::string name;   // unique, e.g. "fdm1600"
  std::string model;  // e.g. "Stratasys FDM 1600"
  Length envelope_x, envelope_y, envelope_z;
  double max_liquefier_c = 0.0;
  double max_chamber_c = 0.0;
};

struct Material {
  int64_t id = 0;
  std::string name;  // unique, e.g. "p400-abs"
  std::string description;
};

// A nozzle tip with the vendor's limits for it (layer thickness and road width).
struct Nozzle {
  int64_t id = 0;
  std::string name;  // unique, e.g. "t12"
  Length tip_diameter;
  Length min_layer, max_layer;
  Length min_road_width, max_road_width;
};

// What a new profile is made of; machine, material and nozzle by name.
struct ProfileSpec {
  std::string name;
  std::string machine, material, nozzle;
  double liquefier_c = 0.0;
  double chamber_c = 0.0;
  double head_speed_mm_per_s = 0.0;
  BuildStyle style = BuildStyle::kRaster;
};

struct Profile {
  int64_t id = 0;
  std::string name;
  Machine machine;
  Material material;
  Nozzle nozzle;
  double liquefier_c = 0.0;
  double chamber_c = 0.0;
  double head_speed_mm_per_s = 0.0;
  BuildStyle style = BuildStyle::kRaster;
  std::string created_at;
};

struct CalibrationRun {
  int64_t id = 0;
  std::string uid;  // stable across export and import
  std::string profile;
  std::string created_at;
  std::string operator_name;
  ParameterSet parameters;
  std::string notes;
  int64_t measurements = 0;  // how many are recorded (filled when read)
};

// Why and by whom a measurement was withdrawn. Measurements are never changed or deleted; a
// withdrawn one stays for history and is left out of every later fit.
struct Withdrawal {
  std::string at;
  std::string operator_name;
  std::string reason;
};

struct Measurement {
  int64_t id = 0;
  int64_t run_id = 0;
  Length thickness;
  double flow_mm3_per_s = 0.0;  // commanded
  Length width;                 // measured
  std::string position;         // where on the part, e.g. "north face, band 2"
  std::optional<Length> z;      // height on the part, when noted
  std::string quality;          // remarks: curl, gaps, delamination
  std::string measured_at;
  std::string operator_name;
  std::optional<Withdrawal> withdrawal;  // set when it has been withdrawn
};

// Where a fit's curves came from.
enum class FitOrigin { kDefault, kFit, kImport, kMigrated };
std::string_view FitOriginName(FitOrigin origin);  // "default", "fit", "import", "migrated"
// The inverse of FitOriginName; anything else is InvalidArgument naming the text.
Result<FitOrigin> ParseFitOrigin(std::string_view text);

struct StoredCurve {
  FlowCurve curve;
  std::optional<CurveResidual> residual;  // absent for defaults and entered tables
};

// A set of curves fitted (or entered) together for one profile, one per thickness.
struct FitRecord {
  int64_t id = 0;
  std::string uid;
  std::string profile;
  FlowModelKind model = FlowModelKind::kContinuous;
  FitOrigin origin = FitOrigin::kFit;
  std::string created_at;
  std::string operator_name;
  std::string notes;
  std::optional<double> rms_mm;
  int64_t points = 0;
  std::vector<std::string> run_uids;  // the runs whose measurements it came from
  std::vector<StoredCurve> curves;    // thinnest first
  bool active = false;                // the profile's current fit
  // Measurements left out as outliers: set by CalibrationDb::Fit (the notes keep the list).
  std::vector<int64_t> left_out;
};

struct AuditEntry {
  int64_t id = 0;
  std::string at;
  std::string operator_name;
  std::string action;  // e.g. "create-run", "add-measurements", "store-fit", "activate"
  std::string entity;  // table the change is about
  std::optional<int64_t> entity_id;
  std::string details;  // a JSON object
};

}  // namespace fdm::calibdb
