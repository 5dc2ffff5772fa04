#include "schema.h"

#include <cassert>

#include <fmt/format.h>

namespace fdm::calibdb {
namespace {

// Version 1: reference data, profiles, runs and measurements; flow curves are per-thickness
// piecewise logarithmic tables with an `active` flag.
constexpr std::string_view kSchema1 = R"sql(
PRAGMA application_id = 1178881347;
CREATE TABLE machines (
  id INTEGER PRIMARY KEY,
  name TEXT NOT NULL UNIQUE CHECK (length(name) BETWEEN 1 AND 64),
  model TEXT NOT NULL,
  envelope_x_mm REAL NOT NULL CHECK (envelope_x_mm > 0 AND envelope_x_mm <= 5000),
  envelope_y_mm REAL NOT NULL CHECK (envelope_y_mm > 0 AND envelope_y_mm <= 5000),
  envelope_z_mm REAL NOT NULL CHECK (envelope_z_mm > 0 AND envelope_z_mm <= 5000),
  max_liquefier_c REAL NOT NULL CHECK (max_liquefier_c > 0 AND max_liquefier_c <= 500),
  max_chamber_c REAL NOT NULL CHECK (max_chamber_c >= 0 AND max_chamber_c <= 200)
);
CREATE TABLE materials (
  id INTEGER PRIMARY KEY,
  name TEXT NOT NULL UNIQUE CHECK (length(name) BETWEEN 1 AND 64),
  description TEXT NOT NULL DEFAULT ''
);
CREATE TABLE nozzles (
  id INTEGER PRIMARY KEY,
  name TEXT NOT NULL UNIQUE CHECK (length(name) BETWEEN 1 AND 64),
  tip_diameter_mm REAL NOT NULL CHECK (tip_diameter_mm > 0 AND tip_diameter_mm <= 5),
  min_layer_mm REAL NOT NULL CHECK (min_layer_mm > 0),
  max_layer_mm REAL NOT NULL CHECK (max_layer_mm > min_layer_mm AND max_layer_mm <= 5),
  min_road_width_mm REAL NOT NULL CHECK (min_road_width_mm > 0),
  max_road_width_mm REAL NOT NULL
    CHECK (max_road_width_mm > min_road_width_mm AND max_road_width_mm <= 20)
);
CREATE TABLE profiles (
  id INTEGER PRIMARY KEY,
  name TEXT NOT NULL UNIQUE CHECK (length(name) BETWEEN 1 AND 64),
  machine_id INTEGER NOT NULL REFERENCES machines(id),
  material_id INTEGER NOT NULL REFERENCES materials(id),
  nozzle_id INTEGER NOT NULL REFERENCES nozzles(id),
  liquefier_c REAL NOT NULL CHECK (liquefier_c > 0 AND liquefier_c <= 500),
  chamber_c REAL NOT NULL CHECK (chamber_c >= 0 AND chamber_c <= 200),
  head_speed_mm_per_s REAL NOT NULL CHECK (head_speed_mm_per_s > 0 AND head_speed_mm_per_s <= 1000),
  build_style TEXT NOT NULL CHECK (build_style IN ('contour', 'raster')),
  created_at TEXT NOT NULL CHECK (created_at GLOB '[0-9][0-9][0-9][0-9]-[0-9][0-9]-[0-9][0-9]T*Z')
);
-- A CHECK cannot see the machine; this keeps a profile inside its machine's temperatures.
CREATE TRIGGER profiles_in_machine_range BEFORE INSERT ON profiles
WHEN NEW.liquefier_c > (SELECT max_liquefier_c FROM machines WHERE id = NEW.machine_id)
  OR NEW.chamber_c > (SELECT max_chamber_c FROM machines WHERE id = NEW.machine_id)
BEGIN
  SELECT RAISE(ABORT, 'profile temperatures are outside the machine''s range');
END;
CREATE TABLE calibration_runs (
  id INTEGER PRIMARY KEY,
  uid TEXT NOT NULL UNIQUE CHECK (length(uid) BETWEEN 1 AND 64),
  profile_id INTEGER NOT NULL REFERENCES profiles(id),
  created_at TEXT NOT NULL CHECK (created_at GLOB '[0-9][0-9][0-9][0-9]-[0-9][0-9]-[0-9][0-9]T*Z'),
  operator TEXT NOT NULL CHECK (length(operator) > 0),
  liquefier_c REAL NOT NULL CHECK (liquefier_c > 0 AND liquefier_c <= 500),
  chamber_c REAL NOT NULL CHECK (chamber_c >= 0 AND chamber_c <= 200),
  build_style TEXT NOT NULL CHECK (build_style IN ('contour', 'raster')),
  flow_setting TEXT NOT NULL CHECK (flow_setting IN ('default', 'adjusted')),
  notes TEXT NOT NULL DEFAULT ''
);
CREATE INDEX calibration_runs_profile ON calibration_runs(profile_id);
CREATE TABLE measurements (
  id INTEGER PRIMARY KEY,
  run_id INTEGER NOT NULL REFERENCES calibration_runs(id),
  layer_thickness_mm REAL NOT NULL CHECK (layer_thickness_mm > 0 AND layer_thickness_mm <= 5),
  flow_mm3_per_s REAL NOT NULL CHECK (flow_mm3_per_s > 0 AND flow_mm3_per_s <= 1000),
  road_width_mm REAL NOT NULL CHECK (road_width_mm > 0 AND road_width_mm <= 20),
  position TEXT NOT NULL DEFAULT '',
  z_mm REAL CHECK (z_mm IS NULL OR (z_mm >= 0 AND z_mm <= 5000)),
  quality TEXT NOT NULL DEFAULT '',
  measured_at TEXT NOT NULL CHECK (measured_at GLOB '[0-9][0-9][0-9][0-9]-[0-9][0-9]-[0-9][0-9]T*Z'),
  operator TEXT NOT NULL CHECK (length(operator) > 0)
);
CREATE INDEX measurements_run ON measurements(run_id);
CREATE TABLE flow_curves (
  id INTEGER PRIMARY KEY,
  profile_id INTEGER NOT NULL REFERENCES profiles(id),
  layer_thickness_mm REAL NOT NULL CHECK (layer_thickness_mm > 0 AND layer_thickness_mm <= 5),
  min_width_mm REAL NOT NULL CHECK (min_width_mm > 0),
  max_width_mm REAL NOT NULL CHECK (max_width_mm > min_width_mm AND max_width_mm <= 20),
  origin TEXT NOT NULL CHECK (origin IN ('default', 'fit', 'import')),
  created_at TEXT NOT NULL CHECK (created_at GLOB '[0-9][0-9][0-9][0-9]-[0-9][0-9]-[0-9][0-9]T*Z'),
  active INTEGER NOT NULL DEFAULT 0 CHECK (active IN (0, 1)),
  UNIQUE (profile_id, origin, created_at, layer_thickness_mm)
);
CREATE TABLE curve_knots (
  curve_id INTEGER NOT NULL REFERENCES flow_curves(id),
  idx INTEGER NOT NULL CHECK (idx >= 0),
  flow_mm3_per_s REAL NOT NULL CHECK (flow_mm3_per_s > 0 AND flow_mm3_per_s <= 1000),
  road_width_mm REAL NOT NULL CHECK (road_width_mm > 0 AND road_width_mm <= 20),
  PRIMARY KEY (curve_id, idx)
);
)sql";

// Version 2: curves are grouped into fits (one per fitting, default set or import) that keep
// the runs they came from; the continuous model's coefficients; activation history replaces
// the `active` flag. Version 1 curves become one piecewise fit per (profile, origin, time).
constexpr std::string_view kSchema2 = R"sql(
CREATE TABLE flow_fits (
  id INTEGER PRIMARY KEY,
  uid TEXT NOT NULL UNIQUE CHECK (length(uid) BETWEEN 1 AND 64),
  profile_id INTEGER NOT NULL REFERENCES profiles(id),
  model TEXT NOT NULL CHECK (model IN ('piecewise_log', 'continuous')),
  origin TEXT NOT NULL CHECK (origin IN ('default', 'fit', 'import', 'migrated')),
  created_at TEXT NOT NULL CHECK (created_at GLOB '[0-9][0-9][0-9][0-9]-[0-9][0-9]-[0-9][0-9]T*Z'),
  operator TEXT NOT NULL CHECK (length(operator) > 0),
  notes TEXT NOT NULL DEFAULT '',
  rms_residual_mm REAL CHECK (rms_residual_mm IS NULL OR rms_residual_mm >= 0),
  points INTEGER NOT NULL DEFAULT 0 CHECK (points >= 0)
);
CREATE INDEX flow_fits_profile ON flow_fits(profile_id);
CREATE TABLE fit_runs (
  fit_id INTEGER NOT NULL REFERENCES flow_fits(id),
  run_id INTEGER NOT NULL REFERENCES calibration_runs(id),
  PRIMARY KEY (fit_id, run_id)
);
CREATE TABLE activations (
  id INTEGER PRIMARY KEY,
  profile_id INTEGER NOT NULL REFERENCES profiles(id),
  fit_id INTEGER NOT NULL REFERENCES flow_fits(id),
  activated_at TEXT NOT NULL
    CHECK (activated_at GLOB '[0-9][0-9][0-9][0-9]-[0-9][0-9]-[0-9][0-9]T*Z'),
  operator TEXT NOT NULL CHECK (length(operator) > 0)
);
CREATE INDEX activations_profile ON activations(profile_id, id);
CREATE TRIGGER activations_own_profile BEFORE INSERT ON activations
WHEN (SELECT profile_id FROM flow_fits WHERE id = NEW.fit_id) IS NOT NEW.profile_id
BEGIN
  SELECT RAISE(ABORT, 'a fit can only be activated for its own profile');
END;

INSERT INTO flow_fits (uid, profile_id, model, origin, created_at, operator, notes)
  SELECT lower(hex(randomblob(16))), profile_id, 'piecewise_log', origin, created_at,
         'schema-1', 'migrated from schema 1'
  FROM flow_curves GROUP BY profile_id, origin, created_at ORDER BY min(id);

CREATE TABLE flow_curves_v2 (
  id INTEGER PRIMARY KEY,
  fit_id INTEGER NOT NULL REFERENCES flow_fits(id),
  layer_thickness_mm REAL NOT NULL CHECK (layer_thickness_mm > 0 AND layer_thickness_mm <= 5),
  min_width_mm REAL NOT NULL CHECK (min_width_mm > 0),
  max_width_mm REAL NOT NULL CHECK (max_width_mm > min_width_mm AND max_width_mm <= 20),
  k0 REAL,
  k1_per_mm REAL,
  c0_mm REAL,
  c1 REAL,
  rms_residual_mm REAL CHECK (rms_residual_mm IS NULL OR rms_residual_mm >= 0),
  max_residual_mm REAL CHECK (max_residual_mm IS NULL OR max_residual_mm >= 0),
  points INTEGER NOT NULL DEFAULT 0 CHECK (points >= 0),
  CHECK ((k0 IS NULL) = (k1_per_mm IS NULL) AND (k0 IS NULL) = (c0_mm IS NULL)
         AND (k0 IS NULL) = (c1 IS NULL)),
  UNIQUE (fit_id, layer_thickness_mm)
);
INSERT INTO flow_curves_v2 (id, fit_id, layer_thickness_mm, min_width_mm, max_width_mm)
  SELECT c.id, f.id, c.layer_thickness_mm, c.min_width_mm, c.max_width_mm
  FROM flow_curves c JOIN flow_fits f
    ON f.profile_id = c.profile_id AND f.origin = c.origin AND f.created_at = c.created_at;
-- Per profile, the newest fit that held an active curve stays active.
INSERT INTO activations (profile_id, fit_id, activated_at, operator)
  SELECT f.profile_id, max(f.id), max(f.created_at), 'schema-1'
  FROM flow_fits f JOIN flow_curves c
    ON f.profile_id = c.profile_id AND f.origin = c.origin AND f.created_at = c.created_at
  WHERE c.active = 1
  GROUP BY f.profile_id;
-- Curve ids are kept, so curve_knots still points at the right rows after the rename.
DROP TABLE flow_curves;
ALTER TABLE flow_curves_v2 RENAME TO flow_curves;
CREATE TRIGGER flow_curves_match_model BEFORE INSERT ON flow_curves
WHEN ((SELECT model FROM flow_fits WHERE id = NEW.fit_id) = 'continuous') != (NEW.k0 IS NOT NULL)
BEGIN
  SELECT RAISE(ABORT, 'a curve''s coefficients must match its fit''s model');
END;
)sql";

// Version 3: the audit log; history (fits, curves, knots, activations, the log) is append-only.
constexpr std::string_view kSchema3 = R"sql(
CREATE TABLE audit_log (
  id INTEGER PRIMARY KEY,
  at TEXT NOT NULL CHECK (at GLOB '[0-9][0-9][0-9][0-9]-[0-9][0-9]-[0-9][0-9]T*Z'),
  operator TEXT NOT NULL CHECK (length(operator) > 0),
  action TEXT NOT NULL CHECK (length(action) > 0),
  entity TEXT NOT NULL,
  entity_id INTEGER,
  profile_id INTEGER REFERENCES profiles(id),
  details TEXT NOT NULL DEFAULT '{}' CHECK (json_valid(details))
);
CREATE INDEX audit_log_profile ON audit_log(profile_id, id);
CREATE TRIGGER audit_log_no_update BEFORE UPDATE ON audit_log
BEGIN SELECT RAISE(ABORT, 'the audit log is append-only'); END;
CREATE TRIGGER audit_log_no_delete BEFORE DELETE ON audit_log
BEGIN SELECT RAISE(ABORT, 'the audit log is append-only'); END;
CREATE TRIGGER flow_fits_no_update BEFORE UPDATE ON flow_fits
BEGIN SELECT RAISE(ABORT, 'fits are kept as they were stored'); END;
CREATE TRIGGER flow_fits_no_delete BEFORE DELETE ON flow_fits
BEGIN SELECT RAISE(ABORT, 'fits are kept as they were stored'); END;
CREATE TRIGGER flow_curves_no_update BEFORE UPDATE ON flow_curves
BEGIN SELECT RAISE(ABORT, 'curves are kept as they were stored'); END;
CREATE TRIGGER flow_curves_no_delete BEFORE DELETE ON flow_curves
BEGIN SELECT RAISE(ABORT, 'curves are kept as they were stored'); END;
CREATE TRIGGER curve_knots_no_update BEFORE UPDATE ON curve_knots
BEGIN SELECT RAISE(ABORT, 'curves are kept as they were stored'); END;
CREATE TRIGGER curve_knots_no_delete BEFORE DELETE ON curve_knots
BEGIN SELECT RAISE(ABORT, 'curves are kept as they were stored'); END;
CREATE TRIGGER activations_no_update BEFORE UPDATE ON activations
BEGIN SELECT RAISE(ABORT, 'activation history is append-only'); END;
CREATE TRIGGER activations_no_delete BEFORE DELETE ON activations
BEGIN SELECT RAISE(ABORT, 'activation history is append-only'); END;
)sql";

// Version 4: measurements are append-only; one is withdrawn by a record that names it, who, when
// and why, and fits leave withdrawn measurements out. A trigger keeps new measurements above the
// physical floors (validate.h), the second line behind the library's checks.
constexpr std::string_view kSchema4 = R"sql(
CREATE TABLE measurement_withdrawals (
  id INTEGER PRIMARY KEY,
  measurement_id INTEGER NOT NULL UNIQUE REFERENCES measurements(id),
  withdrawn_at TEXT NOT NULL
    CHECK (withdrawn_at GLOB '[0-9][0-9][0-9][0-9]-[0-9][0-9]-[0-9][0-9]T*Z'),
  operator TEXT NOT NULL CHECK (length(operator) > 0),
  reason TEXT NOT NULL CHECK (length(reason) > 0)
);
CREATE TRIGGER measurements_above_floor BEFORE INSERT ON measurements
WHEN NEW.road_width_mm < 0.05 OR NEW.flow_mm3_per_s < 0.001 OR NEW.layer_thickness_mm < 0.01
BEGIN
  SELECT RAISE(ABORT, 'a measurement is below the physical floor (width 0.05 mm, flow 0.001 mm3/s, layer 0.01 mm)');
END;
CREATE TRIGGER measurements_no_update BEFORE UPDATE ON measurements
BEGIN SELECT RAISE(ABORT, 'measurements are kept as they were recorded; withdraw one instead'); END;
CREATE TRIGGER measurements_no_delete BEFORE DELETE ON measurements
BEGIN SELECT RAISE(ABORT, 'measurements are kept as they were recorded; withdraw one instead'); END;
CREATE TRIGGER measurement_withdrawals_no_update BEFORE UPDATE ON measurement_withdrawals
BEGIN SELECT RAISE(ABORT, 'withdrawals are append-only'); END;
CREATE TRIGGER measurement_withdrawals_no_delete BEFORE DELETE ON measurement_withdrawals
BEGIN SELECT RAISE(ABORT, 'withdrawals are append-only'); END;
)sql";

constexpr std::string_view kMigrations[kCurrentSchemaVersion] = {kSchema1, kSchema2, kSchema3,
                                                                 kSchema4};

// One migration step inside the caller's transaction: its SQL, a foreign key check, the version.
Status StepOnce(sql::Connection& db, int from) {
  FDM_RETURN_IF_ERROR(db.Exec(MigrationSql(from)));
  // Nothing may point at a row that is gone.
  FDM_ASSIGN_OR_RETURN(sql::Statement check, db.Prepare("PRAGMA foreign_key_check"));
  FDM_ASSIGN_OR_RETURN(bool dangling, check.Step());
  if (dangling) {
    return Status::DataError("migration to schema " + std::to_string(from + 1) +
                             " left a dangling reference in table '" + check.Text(0) + "'");
  }
  return db.Exec("PRAGMA user_version = " + std::to_string(from + 1));
}

}  // namespace

std::string_view MigrationSql(int from) {
  assert(from >= 0 && from < kCurrentSchemaVersion);
  return kMigrations[from];
}

Status NotACalibrationDatabase(std::string_view what) {
  return Status::DataError("not an fdmd calibration database: " + std::string(what) +
                           "; the file was left as it is");
}

Result<int> ReadSchemaVersion(sql::Connection& db) {
  FDM_ASSIGN_OR_RETURN(const int64_t version, db.QueryInt("PRAGMA user_version"));
  FDM_ASSIGN_OR_RETURN(const int64_t app, db.QueryInt("PRAGMA application_id"));
  if (app == kApplicationId) return static_cast<int>(version);
  FDM_ASSIGN_OR_RETURN(const int64_t tables,
                       db.QueryInt("SELECT count(*) FROM sqlite_schema WHERE type = 'table'"));
  if (app != 0 || tables > 0 || version != 0) {
    return NotACalibrationDatabase(fmt::format(
        "it is another program's SQLite database (application id 0x{:08x}, user version {}, {} "
        "table{})",
        static_cast<uint32_t>(app), version, tables, tables == 1 ? "" : "s"));
  }
  return 0;
}

Status Migrate(sql::Connection& db, int from, int target, std::string_view now,
               std::string_view actor) {
  assert(from >= 0 && from <= target && target <= kCurrentSchemaVersion);
  assert(db.InTransaction());
  for (int v = from; v < target; ++v) {
    Status s = StepOnce(db, v);
    if (!s.ok()) return s.WithContext("migrating to schema " + std::to_string(v + 1));
  }
  if (from == target || target < 3) return Status::Ok();
  FDM_ASSIGN_OR_RETURN(sql::Statement audit,
                       db.Prepare("INSERT INTO audit_log (at, operator, action, entity, details) "
                                  "VALUES (?, ?, ?, 'schema', json_object('from', ?, 'to', ?))"));
  audit.Bind(1, now).Bind(2, actor).Bind(3, from == 0 ? "create-database" : "migrate");
  audit.Bind(4, from).Bind(5, target);
  return audit.Run();
}

}  // namespace fdm::calibdb
