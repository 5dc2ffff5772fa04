#include "fdm/calibdb/database.h"

#include <algorithm>
#include <cmath>
#include <ctime>
#include <map>
#include <random>
#include <set>

#include "fdm/calibdb/calibration_block.h"
#include "fdm/calibdb/defaults.h"
#include "fdm/common/json_writer.h"
#include "schema.h"
#include "sqlite.h"
#include "validate.h"

namespace fdm::calibdb {

using sql::Statement;
using sql::Transaction;

std::string_view FitOriginName(FitOrigin origin) {
  switch (origin) {
    case FitOrigin::kDefault:
      return "default";
    case FitOrigin::kFit:
      return "fit";
    case FitOrigin::kImport:
      return "import";
    case FitOrigin::kMigrated:
      return "migrated";
  }
  return "fit";
}

Result<FitOrigin> ParseFitOrigin(std::string_view text) {
  for (FitOrigin o :
       {FitOrigin::kDefault, FitOrigin::kFit, FitOrigin::kImport, FitOrigin::kMigrated}) {
    if (text == FitOriginName(o)) return o;
  }
  return Status::InvalidArgument("unknown fit origin '" + std::string(text) +
                                 "' (default, fit, import or migrated)");
}

namespace {

std::string FormatTime(std::chrono::system_clock::time_point t) {
  const std::time_t secs = std::chrono::system_clock::to_time_t(t);
  std::tm tm{};
  gmtime_r(&secs, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

// 128 random bits as 32 hex digits.
std::string NewUid() {
  std::random_device rd;
  static constexpr char kHex[] = "0123456789abcdef";
  std::string uid;
  for (int i = 0; i < 4; ++i) {
    uint32_t r = rd();
    for (int k = 0; k < 8; ++k, r >>= 4) uid += kHex[r & 0xf];
  }
  return uid;
}

bool Same(double a, double b) { return std::fabs(a - b) <= 1e-9 * std::max(1.0, std::fabs(a)); }

constexpr std::string_view kProfileSelect =
    "SELECT p.id, p.name, p.liquefier_c, p.chamber_c, p.head_speed_mm_per_s, p.build_style, "
    "p.created_at, m.id, m.name, m.model, m.envelope_x_mm, m.envelope_y_mm, m.envelope_z_mm, "
    "m.max_liquefier_c, m.max_chamber_c, t.id, t.name, t.description, n.id, n.name, "
    "n.tip_diameter_mm, n.min_layer_mm, n.max_layer_mm, n.min_road_width_mm, "
    "n.max_road_width_mm FROM profiles p JOIN machines m ON m.id = p.machine_id "
    "JOIN materials t ON t.id = p.material_id JOIN nozzles n ON n.id = p.nozzle_id ";

Machine ReadMachine(const Statement& s, int c) {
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

Nozzle ReadNozzle(const Statement& s, int c) {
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

Profile ReadProfile(const Statement& s) {
  Profile p;
  p.id = s.Int(0);
  p.name = s.Text(1);
  p.liquefier_c = s.Double(2);
  p.chamber_c = s.Double(3);
  p.head_speed_mm_per_s = s.Double(4);
  p.style = s.Text(5) == "contour" ? BuildStyle::kContour : BuildStyle::kRaster;
  p.created_at = s.Text(6);
  p.machine = ReadMachine(s, 7);
  p.material.id = s.Int(15);
  p.material.name = s.Text(16);
  p.material.description = s.Text(17);
  p.nozzle = ReadNozzle(s, 18);
  return p;
}

constexpr std::string_view kRunSelect =
    "SELECT r.id, r.uid, p.name, r.created_at, r.operator, r.liquefier_c, r.chamber_c, "
    "r.build_style, r.flow_setting, r.notes, "
    "(SELECT count(*) FROM measurements m WHERE m.run_id = r.id) "
    "FROM calibration_runs r JOIN profiles p ON p.id = r.profile_id ";

CalibrationRun ReadRun(const Statement& s) {
  CalibrationRun r;
  r.id = s.Int(0);
  r.uid = s.Text(1);
  r.profile = s.Text(2);
  r.created_at = s.Text(3);
  r.operator_name = s.Text(4);
  r.parameters.liquefier_c = s.Double(5);
  r.parameters.chamber_c = s.Double(6);
  r.parameters.style = s.Text(7) == "contour" ? BuildStyle::kContour : BuildStyle::kRaster;
  r.parameters.flow = s.Text(8) == "adjusted" ? FlowSetting::kAdjusted : FlowSetting::kDefault;
  r.notes = s.Text(9);
  r.measurements = s.Int(10);
  return r;
}

constexpr std::string_view kMeasurementSelect =
    "SELECT id, run_id, layer_thickness_mm, flow_mm3_per_s, road_width_mm, position, z_mm, "
    "quality, measured_at, operator FROM measurements ";

Measurement ReadMeasurement(const Statement& s) {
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
  return m;
}

// Collects every row of a prepared query through `read`.
template <typename T, typename F>
Result<std::vector<T>> Collect(Statement& stmt, F read) {
  std::vector<T> out;
  for (;;) {
    Result<bool> row = stmt.Step();
    if (!row) return row.error();
    if (!*row) break;
    out.push_back(read(stmt));
  }
  return out;
}

// Describes the first difference between two values of a record, or returns empty.
std::string Differs(const Machine& a, const Machine& b) {
  if (a.model != b.model) return "model";
  if (!Same(a.envelope_x.mm(), b.envelope_x.mm()) || !Same(a.envelope_y.mm(), b.envelope_y.mm()) ||
      !Same(a.envelope_z.mm(), b.envelope_z.mm())) {
    return "build envelope";
  }
  if (!Same(a.max_liquefier_c, b.max_liquefier_c)) return "maximum liquefier temperature";
  if (!Same(a.max_chamber_c, b.max_chamber_c)) return "maximum chamber temperature";
  return {};
}

std::string Differs(const Nozzle& a, const Nozzle& b) {
  if (!Same(a.tip_diameter.mm(), b.tip_diameter.mm())) return "tip diameter";
  if (!Same(a.min_layer.mm(), b.min_layer.mm()) || !Same(a.max_layer.mm(), b.max_layer.mm())) {
    return "layer range";
  }
  if (!Same(a.min_road_width.mm(), b.min_road_width.mm()) ||
      !Same(a.max_road_width.mm(), b.max_road_width.mm())) {
    return "road width range";
  }
  return {};
}

std::string Differs(const ProfileSpec& a, const Profile& b) {
  if (a.machine != b.machine.name) return "machine";
  if (a.material != b.material.name) return "material";
  if (a.nozzle != b.nozzle.name) return "nozzle";
  if (!Same(a.liquefier_c, b.liquefier_c)) return "liquefier temperature";
  if (!Same(a.chamber_c, b.chamber_c)) return "chamber temperature";
  if (!Same(a.head_speed_mm_per_s, b.head_speed_mm_per_s)) return "head speed";
  if (a.style != b.style) return "build style";
  return {};
}

}  // namespace

struct CalibrationDb::Impl {
  sql::Connection db;
  std::string path;
  int version = 0;
  std::function<std::chrono::system_clock::time_point()> clock;

  std::string Now() const { return FormatTime(clock ? clock() : std::chrono::system_clock::now()); }

  Result<Statement> Prepare(std::string_view sql) { return db.Prepare(sql); }

  // Appends to the audit log. Runs inside the caller's transaction.
  Status Audit(std::string_view actor, std::string_view action, std::string_view entity,
               std::optional<int64_t> entity_id, std::optional<int64_t> profile_id,
               const std::string& details) {
    Result<Statement> s = Prepare(
        "INSERT INTO audit_log (at, operator, action, entity, entity_id, profile_id, details) "
        "VALUES (?, ?, ?, ?, ?, ?, ?)");
    if (!s) return s.error();
    s->Bind(1, Now()).Bind(2, actor).Bind(3, action).Bind(4, entity).Bind(5, entity_id);
    s->Bind(6, profile_id).Bind(7, details);
    return s->Run();
  }

  Result<std::optional<int64_t>> FindId(std::string_view table, std::string_view name) {
    Result<Statement> s = Prepare("SELECT id FROM " + std::string(table) + " WHERE name = ?");
    if (!s) return s.error();
    s->Bind(1, name);
    Result<bool> row = s->Step();
    if (!row) return row.error();
    if (!*row) return std::optional<int64_t>();
    return std::optional<int64_t>(s->Int(0));
  }

  Result<Profile> LoadProfile(std::string_view name) {
    Result<Statement> s = Prepare(std::string(kProfileSelect) + "WHERE p.name = ?");
    if (!s) return s.error();
    s->Bind(1, name);
    Result<bool> row = s->Step();
    if (!row) return row.error();
    if (!*row) return Status::NotFound(UnknownProfileMessage(name));
    return ReadProfile(*s);
  }

  std::string UnknownProfileMessage(std::string_view name) {
    std::string known;
    if (Result<Statement> s = Prepare("SELECT name FROM profiles ORDER BY name")) {
      while (Result<bool> row = s->Step()) {
        if (!*row) break;
        known += known.empty() ? "" : ", ";
        known += s->Text(0);
      }
    }
    return "no profile named '" + std::string(name) + "'" +
           (known.empty() ? " (the database has none)" : " (known: " + known + ")");
  }

  Result<Machine> LoadMachine(std::string_view name) {
    Result<Statement> s = Prepare(
        "SELECT id, name, model, envelope_x_mm, envelope_y_mm, envelope_z_mm, max_liquefier_c, "
        "max_chamber_c FROM machines WHERE name = ?");
    if (!s) return s.error();
    s->Bind(1, name);
    Result<bool> row = s->Step();
    if (!row) return row.error();
    if (!*row) return Status::NotFound("no machine named '" + std::string(name) + "'");
    return ReadMachine(*s, 0);
  }

  Result<Nozzle> LoadNozzle(std::string_view name) {
    Result<Statement> s = Prepare(
        "SELECT id, name, tip_diameter_mm, min_layer_mm, max_layer_mm, min_road_width_mm, "
        "max_road_width_mm FROM nozzles WHERE name = ?");
    if (!s) return s.error();
    s->Bind(1, name);
    Result<bool> row = s->Step();
    if (!row) return row.error();
    if (!*row) return Status::NotFound("no nozzle named '" + std::string(name) + "'");
    return ReadNozzle(*s, 0);
  }

  Result<CalibrationRun> LoadRun(int64_t id) {
    Result<Statement> s = Prepare(std::string(kRunSelect) + "WHERE r.id = ?");
    if (!s) return s.error();
    s->Bind(1, id);
    Result<bool> row = s->Step();
    if (!row) return row.error();
    if (!*row) return Status::NotFound("no calibration run " + std::to_string(id));
    return ReadRun(*s);
  }

  Result<int64_t> InsertMachine(const Machine& m) {
    Result<Statement> s = Prepare(
        "INSERT INTO machines (name, model, envelope_x_mm, envelope_y_mm, envelope_z_mm, "
        "max_liquefier_c, max_chamber_c) VALUES (?, ?, ?, ?, ?, ?, ?)");
    if (!s) return s.error();
    s->Bind(1, m.name).Bind(2, m.model).Bind(3, m.envelope_x.mm()).Bind(4, m.envelope_y.mm());
    s->Bind(5, m.envelope_z.mm()).Bind(6, m.max_liquefier_c).Bind(7, m.max_chamber_c);
    FDM_RETURN_IF_ERROR(s->Run());
    return db.LastInsertRowId();
  }

  Result<int64_t> InsertMaterial(const Material& m) {
    Result<Statement> s = Prepare("INSERT INTO materials (name, description) VALUES (?, ?)");
    if (!s) return s.error();
    s->Bind(1, m.name).Bind(2, m.description);
    FDM_RETURN_IF_ERROR(s->Run());
    return db.LastInsertRowId();
  }

  Result<int64_t> InsertNozzle(const Nozzle& n) {
    Result<Statement> s = Prepare(
        "INSERT INTO nozzles (name, tip_diameter_mm, min_layer_mm, max_layer_mm, "
        "min_road_width_mm, max_road_width_mm) VALUES (?, ?, ?, ?, ?, ?)");
    if (!s) return s.error();
    s->Bind(1, n.name).Bind(2, n.tip_diameter.mm()).Bind(3, n.min_layer.mm());
    s->Bind(4, n.max_layer.mm()).Bind(5, n.min_road_width.mm()).Bind(6, n.max_road_width.mm());
    FDM_RETURN_IF_ERROR(s->Run());
    return db.LastInsertRowId();
  }

  // Checks and inserts a profile inside the caller's transaction.
  Result<int64_t> InsertProfile(const ProfileSpec& spec, std::string_view actor) {
    Result<Machine> machine = LoadMachine(spec.machine);
    if (!machine) return machine.error();
    FDM_RETURN_IF_ERROR(CheckProfile(spec, *machine).WithContext("profile '" + spec.name + "'"));
    Result<std::optional<int64_t>> material = FindId("materials", spec.material);
    if (!material) return material.error();
    if (!*material) return Status::NotFound("no material named '" + spec.material + "'");
    Result<Nozzle> nozzle = LoadNozzle(spec.nozzle);
    if (!nozzle) return nozzle.error();
    Result<std::optional<int64_t>> existing = FindId("profiles", spec.name);
    if (!existing) return existing.error();
    if (*existing) return Status::InvalidArgument("a profile named '" + spec.name + "' exists");
    Result<Statement> s = Prepare(
        "INSERT INTO profiles (name, machine_id, material_id, nozzle_id, liquefier_c, "
        "chamber_c, head_speed_mm_per_s, build_style, created_at) VALUES (?,?,?,?,?,?,?,?,?)");
    if (!s) return s.error();
    s->Bind(1, spec.name).Bind(2, machine->id).Bind(3, **material).Bind(4, nozzle->id);
    s->Bind(5, spec.liquefier_c).Bind(6, spec.chamber_c).Bind(7, spec.head_speed_mm_per_s);
    s->Bind(8, BuildStyleName(spec.style)).Bind(9, Now());
    FDM_RETURN_IF_ERROR(s->Run());
    const int64_t id = db.LastInsertRowId();
    JsonWriter d(false);
    d.BeginObject().Member("name", spec.name).Member("machine", spec.machine);
    d.Member("material", spec.material).Member("nozzle", spec.nozzle);
    d.Member("liquefier_c", spec.liquefier_c).Member("chamber_c", spec.chamber_c);
    d.Member("head_speed_mm_per_s", spec.head_speed_mm_per_s);
    d.Member("build_style", BuildStyleName(spec.style)).EndObject();
    FDM_RETURN_IF_ERROR(Audit(actor, "create-profile", "profiles", id, id, d.str()));
    return id;
  }

  Result<int64_t> InsertRun(const CalibrationRun& r, int64_t profile_id) {
    Result<Statement> s = Prepare(
        "INSERT INTO calibration_runs (uid, profile_id, created_at, operator, liquefier_c, "
        "chamber_c, build_style, flow_setting, notes) VALUES (?,?,?,?,?,?,?,?,?)");
    if (!s) return s.error();
    s->Bind(1, r.uid).Bind(2, profile_id).Bind(3, r.created_at).Bind(4, r.operator_name);
    s->Bind(5, r.parameters.liquefier_c).Bind(6, r.parameters.chamber_c);
    s->Bind(7, BuildStyleName(r.parameters.style)).Bind(8, FlowSettingName(r.parameters.flow));
    s->Bind(9, r.notes);
    FDM_RETURN_IF_ERROR(s->Run());
    return db.LastInsertRowId();
  }

  // Inserts measurements (already checked) of run `run_id`, filling empty time and operator.
  Result<std::vector<int64_t>> InsertMeasurements(int64_t run_id,
                                                  const std::vector<Measurement>& ms,
                                                  std::string_view actor) {
    Result<Statement> s = Prepare(
        "INSERT INTO measurements (run_id, layer_thickness_mm, flow_mm3_per_s, road_width_mm, "
        "position, z_mm, quality, measured_at, operator) VALUES (?,?,?,?,?,?,?,?,?)");
    if (!s) return s.error();
    const std::string now = Now();
    std::vector<int64_t> ids;
    for (const Measurement& m : ms) {
      s->Bind(1, run_id).Bind(2, m.thickness.mm()).Bind(3, m.flow_mm3_per_s);
      s->Bind(4, m.width.mm()).Bind(5, m.position);
      s->Bind(6, m.z ? std::optional<double>(m.z->mm()) : std::nullopt).Bind(7, m.quality);
      s->Bind(8, m.measured_at.empty() ? now : m.measured_at);
      s->Bind(9, m.operator_name.empty() ? std::string(actor) : m.operator_name);
      FDM_RETURN_IF_ERROR(s->Run());
      ids.push_back(db.LastInsertRowId());
    }
    return ids;
  }

  // Inserts a fit with its curves, knots and runs inside the caller's transaction.
  Result<int64_t> InsertFit(const FitRecord& fit, int64_t profile_id,
                            const std::vector<int64_t>& run_ids) {
    Result<Statement> f = Prepare(
        "INSERT INTO flow_fits (uid, profile_id, model, origin, created_at, operator, notes, "
        "rms_residual_mm, points) VALUES (?,?,?,?,?,?,?,?,?)");
    if (!f) return f.error();
    f->Bind(1, fit.uid).Bind(2, profile_id).Bind(3, FlowModelKindName(fit.model));
    f->Bind(4, FitOriginName(fit.origin)).Bind(5, fit.created_at).Bind(6, fit.operator_name);
    f->Bind(7, fit.notes).Bind(8, fit.rms_mm).Bind(9, fit.points);
    FDM_RETURN_IF_ERROR(f->Run());
    const int64_t fit_id = db.LastInsertRowId();
    Result<Statement> c = Prepare(
        "INSERT INTO flow_curves (fit_id, layer_thickness_mm, min_width_mm, max_width_mm, k0, "
        "k1_per_mm, c0_mm, c1, rms_residual_mm, max_residual_mm, points) "
        "VALUES (?,?,?,?,?,?,?,?,?,?,?)");
    Result<Statement> k = Prepare(
        "INSERT INTO curve_knots (curve_id, idx, flow_mm3_per_s, road_width_mm) "
        "VALUES (?,?,?,?)");
    if (!c) return c.error();
    if (!k) return k.error();
    for (const StoredCurve& sc : fit.curves) {
      const FlowCurve& curve = sc.curve;
      c->Bind(1, fit_id).Bind(2, curve.thickness().mm()).Bind(3, curve.min_width().mm());
      c->Bind(4, curve.max_width().mm());
      if (curve.kind() == FlowModelKind::kContinuous) {
        const ContinuousCoefficients& co = curve.coefficients();
        c->Bind(5, co.k0).Bind(6, co.k1_per_mm).Bind(7, co.c0_mm).Bind(8, co.c1);
      } else {
        c->BindNull(5).BindNull(6).BindNull(7).BindNull(8);
      }
      if (sc.residual) {
        c->Bind(9, sc.residual->rms_mm).Bind(10, sc.residual->max_abs_mm);
        c->Bind(11, sc.residual->points);
      } else {
        c->BindNull(9).BindNull(10).Bind(11, 0);
      }
      FDM_RETURN_IF_ERROR(c->Run());
      const int64_t curve_id = db.LastInsertRowId();
      for (size_t i = 0; i < curve.knots().size(); ++i) {
        k->Bind(1, curve_id).Bind(2, static_cast<int64_t>(i));
        k->Bind(3, curve.knots()[i].flow_mm3_per_s).Bind(4, curve.knots()[i].width_mm);
        FDM_RETURN_IF_ERROR(k->Run());
      }
    }
    Result<Statement> r = Prepare("INSERT INTO fit_runs (fit_id, run_id) VALUES (?, ?)");
    if (!r) return r.error();
    for (int64_t run : run_ids) {
      r->Bind(1, fit_id).Bind(2, run);
      FDM_RETURN_IF_ERROR(r->Run());
    }
    return fit_id;
  }

  Status InsertActivation(int64_t profile_id, int64_t fit_id, std::string_view actor) {
    Result<Statement> s = Prepare(
        "INSERT INTO activations (profile_id, fit_id, activated_at, operator) "
        "VALUES (?, ?, ?, ?)");
    if (!s) return s.error();
    s->Bind(1, profile_id).Bind(2, fit_id).Bind(3, Now()).Bind(4, actor);
    return s->Run();
  }

  Result<std::optional<int64_t>> ActiveFitId(int64_t profile_id) {
    Result<Statement> s =
        Prepare("SELECT fit_id FROM activations WHERE profile_id = ? ORDER BY id DESC LIMIT 1");
    if (!s) return s.error();
    s->Bind(1, profile_id);
    Result<bool> row = s->Step();
    if (!row) return row.error();
    if (!*row) return std::optional<int64_t>();
    return std::optional<int64_t>(s->Int(0));
  }

  // Reads curve rows of a fit and rebuilds (and so re-validates) each FlowCurve.
  Result<std::vector<StoredCurve>> LoadCurves(int64_t fit_id, double head_speed) {
    Result<Statement> c = Prepare(
        "SELECT id, layer_thickness_mm, min_width_mm, max_width_mm, k0, k1_per_mm, c0_mm, c1, "
        "rms_residual_mm, max_residual_mm, points FROM flow_curves WHERE fit_id = ? "
        "ORDER BY layer_thickness_mm");
    Result<Statement> k = Prepare(
        "SELECT flow_mm3_per_s, road_width_mm FROM curve_knots WHERE curve_id = ? ORDER BY idx");
    if (!c) return c.error();
    if (!k) return k.error();
    c->Bind(1, fit_id);
    std::vector<StoredCurve> out;
    for (;;) {
      Result<bool> row = c->Step();
      if (!row) return row.error();
      if (!*row) break;
      const Length h = Length::Mm(c->Double(1));
      const Length lo = Length::Mm(c->Double(2)), hi = Length::Mm(c->Double(3));
      Result<FlowCurve> curve = Status::Internal("unset");
      if (!c->IsNull(4)) {
        ContinuousCoefficients co{c->Double(4), c->Double(5), c->Double(6), c->Double(7)};
        curve = FlowCurve::Continuous(h, head_speed, co, lo, hi);
      } else {
        k->Reset();
        k->Bind(1, c->Int(0));
        Result<std::vector<FlowKnot>> knots = Collect<FlowKnot>(*k, [](const Statement& s) {
          return FlowKnot{s.Double(0), s.Double(1)};
        });
        if (!knots) return knots.error();
        curve = FlowCurve::PiecewiseLog(h, head_speed, std::move(*knots), lo, hi);
      }
      if (!curve) {
        return Status::DataError("fit " + std::to_string(fit_id) +
                                 " holds a curve that is not valid: " + curve.error().message());
      }
      std::optional<CurveResidual> residual;
      if (!c->IsNull(8)) {
        residual = CurveResidual{h, static_cast<int>(c->Int(10)), c->Double(8), c->Double(9)};
      }
      out.push_back({std::move(*curve), residual});
    }
    return out;
  }

  Result<FitRecord> LoadFit(int64_t fit_id) {
    Result<Statement> f = Prepare(
        "SELECT f.id, f.uid, p.name, f.model, f.origin, f.created_at, f.operator, f.notes, "
        "f.rms_residual_mm, f.points, p.head_speed_mm_per_s, p.id FROM flow_fits f "
        "JOIN profiles p ON p.id = f.profile_id WHERE f.id = ?");
    if (!f) return f.error();
    f->Bind(1, fit_id);
    Result<bool> row = f->Step();
    if (!row) return row.error();
    if (!*row) return Status::NotFound("no fit " + std::to_string(fit_id));
    FitRecord fit;
    fit.id = f->Int(0);
    fit.uid = f->Text(1);
    fit.profile = f->Text(2);
    fit.model =
        f->Text(3) == "continuous" ? FlowModelKind::kContinuous : FlowModelKind::kPiecewiseLog;
    Result<FitOrigin> origin = ParseFitOrigin(f->Text(4));
    fit.origin = origin ? *origin : FitOrigin::kFit;
    fit.created_at = f->Text(5);
    fit.operator_name = f->Text(6);
    fit.notes = f->Text(7);
    fit.rms_mm = f->OptionalDouble(8);
    fit.points = f->Int(9);
    const double head_speed = f->Double(10);
    const int64_t profile_id = f->Int(11);
    Result<std::vector<StoredCurve>> curves = LoadCurves(fit_id, head_speed);
    if (!curves) return curves.error();
    fit.curves = std::move(*curves);
    Result<Statement> r = Prepare(
        "SELECT r.uid FROM fit_runs fr JOIN calibration_runs r ON r.id = fr.run_id "
        "WHERE fr.fit_id = ? ORDER BY r.id");
    if (!r) return r.error();
    r->Bind(1, fit_id);
    Result<std::vector<std::string>> uids =
        Collect<std::string>(*r, [](const Statement& s) { return s.Text(0); });
    if (!uids) return uids.error();
    fit.run_uids = std::move(*uids);
    Result<std::optional<int64_t>> active = ActiveFitId(profile_id);
    if (!active) return active.error();
    fit.active = *active && **active == fit_id;
    return fit;
  }

  // Import, step 1: machine, material, nozzle and profile, matched by name and added when
  // missing. Inside the caller's transaction.
  Result<Profile> ImportReference(const ExchangeDocument& doc, std::string_view actor,
                                  ImportSummary& sum) {
    Result<Machine> machine = LoadMachine(doc.machine.name);
    if (machine) {
      if (std::string d = Differs(doc.machine, *machine); !d.empty()) {
        return Status::InvalidArgument("machine '" + doc.machine.name +
                                       "' in the file differs from "
                                       "the database's (" +
                                       d + ")");
      }
    } else if (machine.error().code() == StatusCode::kNotFound) {
      Result<int64_t> id = InsertMachine(doc.machine);
      if (!id) return id.error();
      sum.machine_added = true;
    } else {
      return machine.error();
    }
    Result<std::optional<int64_t>> material = FindId("materials", doc.material.name);
    if (!material) return material.error();
    if (!*material) {
      Result<int64_t> id = InsertMaterial(doc.material);
      if (!id) return id.error();
      sum.material_added = true;
    }
    Result<Nozzle> nozzle = LoadNozzle(doc.nozzle.name);
    if (nozzle) {
      if (std::string d = Differs(doc.nozzle, *nozzle); !d.empty()) {
        return Status::InvalidArgument("nozzle '" + doc.nozzle.name +
                                       "' in the file differs from "
                                       "the database's (" +
                                       d + ")");
      }
    } else if (nozzle.error().code() == StatusCode::kNotFound) {
      Result<int64_t> id = InsertNozzle(doc.nozzle);
      if (!id) return id.error();
      sum.nozzle_added = true;
    } else {
      return nozzle.error();
    }
    Result<Profile> profile = LoadProfile(doc.profile.name);
    if (profile) {
      if (std::string d = Differs(doc.profile, *profile); !d.empty()) {
        return Status::InvalidArgument("profile '" + doc.profile.name +
                                       "' in the file differs from the database's (" + d + ")");
      }
    } else if (profile.error().code() == StatusCode::kNotFound) {
      Result<int64_t> id = InsertProfile(doc.profile, actor);
      if (!id) return id.error();
      sum.profile_added = true;
      profile = LoadProfile(doc.profile.name);
      if (!profile) return profile.error();
    } else {
      return profile.error();
    }
    return profile;
  }

  // Import, step 2: runs and their measurements, by uid; fills `run_ids` (uid to row id).
  Status ImportRuns(const ExchangeDocument& doc, const Profile& profile_row, std::string_view actor,
                    ImportSummary& sum, std::map<std::string, int64_t>& run_ids) {
    const Profile* profile = &profile_row;
    Result<Statement> find_run = Prepare(
        "SELECT r.id, p.name FROM calibration_runs r JOIN profiles p "
        "ON p.id = r.profile_id WHERE r.uid = ?");
    if (!find_run) return find_run.error();
    for (const ExchangeRun& er : doc.runs) {
      const CalibrationRun& run = er.run;
      find_run->Reset();
      find_run->Bind(1, run.uid);
      Result<bool> row = find_run->Step();
      if (!row) return row.error();
      if (*row) {
        if (find_run->Text(1) != profile->name) {
          return Status::InvalidArgument("run " + run.uid + " is in the database under profile '" +
                                         find_run->Text(1) + "'");
        }
        run_ids[run.uid] = find_run->Int(0);
        ++sum.runs_skipped;
        continue;
      }
      if (!Same(run.parameters.liquefier_c, profile->liquefier_c) ||
          !Same(run.parameters.chamber_c, profile->chamber_c) ||
          run.parameters.style != profile->style) {
        return Status::InvalidArgument("run " + run.uid + " was made with " +
                                       FormatParameterSet(run.parameters) +
                                       ", which is not profile '" + profile->name + "'s setting");
      }
      for (size_t i = 0; i < er.measurements.size(); ++i) {
        Status s = CheckMeasurement(er.measurements[i], profile->nozzle);
        if (!s.ok()) {
          return s.WithContext("run " + run.uid + ", measurement " + std::to_string(i + 1));
        }
      }
      Result<int64_t> id = InsertRun(run, profile->id);
      if (!id) return id.error();
      run_ids[run.uid] = *id;
      if (!er.measurements.empty()) {
        Result<std::vector<int64_t>> ms = InsertMeasurements(*id, er.measurements, actor);
        if (!ms) return ms.error();
        sum.measurements_added += static_cast<int>(ms->size());
      }
      ++sum.runs_added;
    }
    return Status::Ok();
  }

  // Import, step 3: fits by uid; the runs they name must be in the file or the database.
  Status ImportFits(const ExchangeDocument& doc, const Profile& profile_row,
                    const std::map<std::string, int64_t>& run_ids, ImportSummary& sum) {
    const Profile* profile = &profile_row;
    Result<Statement> find_run =
        Prepare("SELECT id FROM calibration_runs WHERE uid = ? AND profile_id = ?");
    if (!find_run) return find_run.error();
    find_run->Bind(2, profile->id);
    Result<Statement> find_fit = Prepare(
        "SELECT f.id, p.name FROM flow_fits f JOIN profiles p ON p.id = f.profile_id "
        "WHERE f.uid = ?");
    if (!find_fit) return find_fit.error();
    for (const FitRecord& fit : doc.fits) {
      find_fit->Reset();
      find_fit->Bind(1, fit.uid);
      Result<bool> row = find_fit->Step();
      if (!row) return row.error();
      if (*row) {
        if (find_fit->Text(1) != profile->name) {
          return Status::InvalidArgument("fit " + fit.uid + " is in the database under profile '" +
                                         find_fit->Text(1) + "'");
        }
        ++sum.fits_skipped;
        continue;
      }
      std::vector<int64_t> runs;
      for (const std::string& uid : fit.run_uids) {
        auto it = run_ids.find(uid);
        if (it == run_ids.end()) {
          find_run->Reset();
          find_run->Bind(1, uid);
          Result<bool> r = find_run->Step();
          if (!r) return r.error();
          if (!*r) {
            return Status::InvalidArgument("fit " + fit.uid + " names run " + uid +
                                           ", which is neither in the file nor in the database "
                                           "under this profile");
          }
          runs.push_back(find_run->Int(0));
        } else {
          runs.push_back(it->second);
        }
      }
      for (const StoredCurve& c : fit.curves) {
        if (!Same(c.curve.head_speed_mm_per_s(), profile->head_speed_mm_per_s)) {
          return Status::InvalidArgument("fit " + fit.uid +
                                         " assumes a head speed other than its profile's");
        }
      }
      Result<int64_t> id = InsertFit(fit, profile->id, runs);
      if (!id) return id.error();
      ++sum.fits_added;
    }
    return Status::Ok();
  }

  Status SeedDefaults(std::string_view actor) {
    Result<Transaction> tx = Transaction::Begin(db, Transaction::Kind::kImmediate);
    if (!tx) return tx.error();
    Result<int64_t> machines = db.QueryInt("SELECT count(*) FROM machines");
    if (!machines) return machines.error();
    if (*machines > 0) return tx->Commit();  // another process seeded it first
    const Machine machine = DefaultMachine();
    const Material material = DefaultMaterial();
    const Nozzle nozzle = DefaultNozzle();
    Result<int64_t> id = InsertMachine(machine);
    if (id) id = InsertMaterial(material);
    if (id) id = InsertNozzle(nozzle);
    if (!id) return id.error();
    Result<int64_t> profile_id = InsertProfile(DefaultProfileSpec(), actor);
    if (!profile_id) return profile_id.error();
    FitRecord fit;
    fit.uid = kDefaultFitUid;
    fit.model = FlowModelKind::kContinuous;
    fit.origin = FitOrigin::kDefault;
    fit.created_at = Now();
    fit.operator_name = std::string(actor);
    fit.notes =
        "defaults, not measurements: volume conservation with a stadium road, Q = v (w h - "
        "(1 - pi/4) h^2), over the vendor's road widths 0.012 to 0.040 in";
    for (FlowCurve& c : DefaultCurves()) fit.curves.push_back({std::move(c), std::nullopt});
    Result<int64_t> fit_id = InsertFit(fit, *profile_id, {});
    if (!fit_id) return fit_id.error();
    FDM_RETURN_IF_ERROR(InsertActivation(*profile_id, *fit_id, actor));
    FDM_RETURN_IF_ERROR(Audit(actor, "seed-defaults", "flow_fits", *fit_id, *profile_id,
                              "{\"fit_uid\":\"" + std::string(kDefaultFitUid) + "\"}"));
    return tx->Commit();
  }
};

CalibrationDb::CalibrationDb(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
CalibrationDb::CalibrationDb(CalibrationDb&&) noexcept = default;
CalibrationDb& CalibrationDb::operator=(CalibrationDb&&) noexcept = default;
CalibrationDb::~CalibrationDb() = default;

const std::string& CalibrationDb::path() const { return impl_->path; }
int CalibrationDb::schema_version() const { return impl_->version; }

Result<CalibrationDb> CalibrationDb::Open(const std::string& path, const OpenOptions& options) {
  int flags = SQLITE_OPEN_READWRITE | (options.create ? SQLITE_OPEN_CREATE : 0);
  Result<sql::Connection> conn = sql::Connection::Open(path, flags);
  if (!conn) return conn.error();
  auto impl = std::make_unique<Impl>();
  impl->db = std::move(*conn);
  impl->path = path;
  impl->clock = options.clock;
  sql::Connection& db = impl->db;
  sqlite3_busy_timeout(db.get(), static_cast<int>(options.busy_timeout.count()));
  auto ctx = [&](const Status& s) { return s.WithContext(path); };
  Result<std::string> mode = db.QueryText("PRAGMA journal_mode = WAL");
  if (!mode) return ctx(mode.error());
  if (*mode != "wal") {
    return Status::IoError(path + ": cannot switch the database to WAL mode (got '" + *mode + "')");
  }
  Status s = db.Exec("PRAGMA synchronous = FULL");
  if (!s.ok()) return ctx(s);
  Result<int64_t> before = db.QueryInt("PRAGMA user_version");
  if (!before) return ctx(before.error());
  const int target = options.schema_version < 0 ? kCurrentSchemaVersion : options.schema_version;
  if (target > kCurrentSchemaVersion) {
    return Status::InvalidArgument("schema version " + std::to_string(target) +
                                   " does not exist (current is " +
                                   std::to_string(kCurrentSchemaVersion) + ")");
  }
  s = Migrate(db, target, impl->Now(), options.actor);
  if (!s.ok()) return ctx(s);
  Result<int64_t> after = db.QueryInt("PRAGMA user_version");
  if (!after) return ctx(after.error());
  impl->version = static_cast<int>(*after);
  if (*before == 0 && options.seed_defaults && impl->version == kCurrentSchemaVersion) {
    s = impl->SeedDefaults(options.actor);
    if (!s.ok()) return ctx(s.WithContext("storing the defaults"));
  }
  return CalibrationDb(std::move(impl));
}

Result<int64_t> CalibrationDb::AddMachine(const Machine& machine, std::string_view actor) {
  FDM_RETURN_IF_ERROR(CheckMachine(machine));
  Result<Transaction> tx = Transaction::Begin(impl_->db, Transaction::Kind::kImmediate);
  if (!tx) return tx.error();
  Result<std::optional<int64_t>> existing = impl_->FindId("machines", machine.name);
  if (!existing) return existing.error();
  if (*existing) return Status::InvalidArgument("a machine named '" + machine.name + "' exists");
  Result<int64_t> id = impl_->InsertMachine(machine);
  if (!id) return id;
  std::string d = "{\"name\":";
  AppendJsonString(d, machine.name);
  FDM_RETURN_IF_ERROR(
      impl_->Audit(actor, "create-machine", "machines", *id, std::nullopt, d + "}"));
  FDM_RETURN_IF_ERROR(tx->Commit());
  return id;
}

Result<int64_t> CalibrationDb::AddMaterial(const Material& material, std::string_view actor) {
  FDM_RETURN_IF_ERROR(CheckMaterial(material));
  Result<Transaction> tx = Transaction::Begin(impl_->db, Transaction::Kind::kImmediate);
  if (!tx) return tx.error();
  Result<std::optional<int64_t>> existing = impl_->FindId("materials", material.name);
  if (!existing) return existing.error();
  if (*existing) {
    return Status::InvalidArgument("a material named '" + material.name + "' exists");
  }
  Result<int64_t> id = impl_->InsertMaterial(material);
  if (!id) return id;
  std::string d = "{\"name\":";
  AppendJsonString(d, material.name);
  FDM_RETURN_IF_ERROR(
      impl_->Audit(actor, "create-material", "materials", *id, std::nullopt, d + "}"));
  FDM_RETURN_IF_ERROR(tx->Commit());
  return id;
}

Result<int64_t> CalibrationDb::AddNozzle(const Nozzle& nozzle, std::string_view actor) {
  FDM_RETURN_IF_ERROR(CheckNozzle(nozzle));
  Result<Transaction> tx = Transaction::Begin(impl_->db, Transaction::Kind::kImmediate);
  if (!tx) return tx.error();
  Result<std::optional<int64_t>> existing = impl_->FindId("nozzles", nozzle.name);
  if (!existing) return existing.error();
  if (*existing) return Status::InvalidArgument("a nozzle named '" + nozzle.name + "' exists");
  Result<int64_t> id = impl_->InsertNozzle(nozzle);
  if (!id) return id;
  std::string d = "{\"name\":";
  AppendJsonString(d, nozzle.name);
  FDM_RETURN_IF_ERROR(impl_->Audit(actor, "create-nozzle", "nozzles", *id, std::nullopt, d + "}"));
  FDM_RETURN_IF_ERROR(tx->Commit());
  return id;
}

Result<std::vector<Machine>> CalibrationDb::ListMachines() {
  Result<Statement> s = impl_->Prepare(
      "SELECT id, name, model, envelope_x_mm, envelope_y_mm, envelope_z_mm, max_liquefier_c, "
      "max_chamber_c FROM machines ORDER BY name");
  if (!s) return s.error();
  return Collect<Machine>(*s, [](const Statement& st) { return ReadMachine(st, 0); });
}

Result<std::vector<Material>> CalibrationDb::ListMaterials() {
  Result<Statement> s = impl_->Prepare("SELECT id, name, description FROM materials ORDER BY name");
  if (!s) return s.error();
  return Collect<Material>(*s, [](const Statement& st) {
    return Material{st.Int(0), st.Text(1), st.Text(2)};
  });
}

Result<std::vector<Nozzle>> CalibrationDb::ListNozzles() {
  Result<Statement> s = impl_->Prepare(
      "SELECT id, name, tip_diameter_mm, min_layer_mm, max_layer_mm, min_road_width_mm, "
      "max_road_width_mm FROM nozzles ORDER BY name");
  if (!s) return s.error();
  return Collect<Nozzle>(*s, [](const Statement& st) { return ReadNozzle(st, 0); });
}

Result<Profile> CalibrationDb::AddProfile(const ProfileSpec& spec, std::string_view actor) {
  FDM_RETURN_IF_ERROR(CheckName("profile name", spec.name));
  Result<Transaction> tx = Transaction::Begin(impl_->db, Transaction::Kind::kImmediate);
  if (!tx) return tx.error();
  Result<int64_t> id = impl_->InsertProfile(spec, actor);
  if (!id) return id.error();
  FDM_RETURN_IF_ERROR(tx->Commit());
  return impl_->LoadProfile(spec.name);
}

Result<std::vector<Profile>> CalibrationDb::ListProfiles() {
  Result<Statement> s = impl_->Prepare(std::string(kProfileSelect) + "ORDER BY p.name");
  if (!s) return s.error();
  return Collect<Profile>(*s, ReadProfile);
}

Result<Profile> CalibrationDb::GetProfile(std::string_view name) {
  return impl_->LoadProfile(name);
}

Result<CalibrationRun> CalibrationDb::CreateRun(std::string_view profile, FlowSetting flow,
                                                std::string_view actor, std::string_view notes) {
  FDM_RETURN_IF_ERROR(CheckText("operator", actor, 100));
  if (actor.empty()) return Status::InvalidArgument("a calibration run needs an operator");
  FDM_RETURN_IF_ERROR(CheckText("notes", notes));
  Result<Transaction> tx = Transaction::Begin(impl_->db, Transaction::Kind::kImmediate);
  if (!tx) return tx.error();
  Result<Profile> p = impl_->LoadProfile(profile);
  if (!p) return p.error();
  CalibrationRun run;
  run.uid = NewUid();
  run.profile = p->name;
  run.created_at = impl_->Now();
  run.operator_name = std::string(actor);
  run.parameters = {p->liquefier_c, p->chamber_c, p->style, flow};
  run.notes = std::string(notes);
  Result<int64_t> id = impl_->InsertRun(run, p->id);
  if (!id) return id.error();
  JsonWriter d(false);
  d.BeginObject()
      .Member("uid", run.uid)
      .Member("parameter_set", FormatParameterSet(run.parameters));
  d.EndObject();
  FDM_RETURN_IF_ERROR(impl_->Audit(actor, "create-run", "calibration_runs", *id, p->id, d.str()));
  FDM_RETURN_IF_ERROR(tx->Commit());
  run.id = *id;
  return run;
}

Result<CalibrationRun> CalibrationDb::GetRun(int64_t run_id) { return impl_->LoadRun(run_id); }

Result<std::vector<CalibrationRun>> CalibrationDb::ListRuns(std::string_view profile) {
  Result<Profile> p = impl_->LoadProfile(profile);
  if (!p) return p.error();
  Result<Statement> s =
      impl_->Prepare(std::string(kRunSelect) + "WHERE r.profile_id = ? ORDER BY r.id");
  if (!s) return s.error();
  s->Bind(1, p->id);
  return Collect<CalibrationRun>(*s, ReadRun);
}

Result<std::vector<int64_t>> CalibrationDb::AddMeasurements(
    int64_t run_id, const std::vector<Measurement>& measurements, std::string_view actor) {
  if (measurements.empty()) return Status::InvalidArgument("no measurements to add");
  if (actor.empty()) return Status::InvalidArgument("measurements need an operator");
  FDM_RETURN_IF_ERROR(CheckText("operator", actor, 100));
  Result<Transaction> tx = Transaction::Begin(impl_->db, Transaction::Kind::kImmediate);
  if (!tx) return tx.error();
  Result<CalibrationRun> run = impl_->LoadRun(run_id);
  if (!run) return run.error();
  Result<Profile> profile = impl_->LoadProfile(run->profile);
  if (!profile) return profile.error();
  for (size_t i = 0; i < measurements.size(); ++i) {
    Status s = CheckMeasurement(measurements[i], profile->nozzle);
    if (!s.ok()) {
      return measurements.size() == 1 ? s
                                      : s.WithContext("measurement " + std::to_string(i + 1) +
                                                      " of " + std::to_string(measurements.size()));
    }
  }
  Result<std::vector<int64_t>> ids = impl_->InsertMeasurements(run_id, measurements, actor);
  if (!ids) return ids;
  JsonWriter d(false);
  d.BeginObject().Member("run_uid", run->uid).Member("count", static_cast<int64_t>(ids->size()));
  d.Member("first_id", ids->front()).Member("last_id", ids->back()).EndObject();
  FDM_RETURN_IF_ERROR(
      impl_->Audit(actor, "add-measurements", "calibration_runs", run_id, profile->id, d.str()));
  FDM_RETURN_IF_ERROR(tx->Commit());
  return ids;
}

Result<std::vector<Measurement>> CalibrationDb::ListMeasurements(int64_t run_id) {
  Result<CalibrationRun> run = impl_->LoadRun(run_id);
  if (!run) return run.error();
  Result<Statement> s =
      impl_->Prepare(std::string(kMeasurementSelect) + "WHERE run_id = ? ORDER BY id");
  if (!s) return s.error();
  s->Bind(1, run_id);
  return Collect<Measurement>(*s, ReadMeasurement);
}

Result<FitRecord> CalibrationDb::Fit(std::string_view profile, const FitRequest& request,
                                     std::string_view actor) {
  if (actor.empty()) return Status::InvalidArgument("a fit needs an operator");
  FDM_RETURN_IF_ERROR(CheckText("operator", actor, 100));
  FDM_RETURN_IF_ERROR(CheckText("notes", request.notes));
  // The whole fit is one write transaction, so it sees exactly the measurements it records.
  Result<Transaction> tx = Transaction::Begin(impl_->db, Transaction::Kind::kImmediate);
  if (!tx) return tx.error();
  Result<Profile> p = impl_->LoadProfile(profile);
  if (!p) return p.error();
  std::vector<int64_t> run_ids = request.run_ids;
  if (run_ids.empty()) {
    Result<Statement> s =
        impl_->Prepare("SELECT id FROM calibration_runs WHERE profile_id = ? ORDER BY id");
    if (!s) return s.error();
    s->Bind(1, p->id);
    Result<std::vector<int64_t>> all =
        Collect<int64_t>(*s, [](const Statement& st) { return st.Int(0); });
    if (!all) return all.error();
    run_ids = std::move(*all);
  }
  std::vector<FitPoint> points;
  std::vector<int64_t> used_runs;
  for (int64_t id : run_ids) {
    Result<CalibrationRun> run = impl_->LoadRun(id);
    if (!run) return run.error();
    if (run->profile != p->name) {
      return Status::InvalidArgument("run " + std::to_string(id) + " belongs to profile '" +
                                     run->profile + "', not '" + p->name + "'");
    }
    Result<Statement> s =
        impl_->Prepare(std::string(kMeasurementSelect) + "WHERE run_id = ? ORDER BY id");
    if (!s) return s.error();
    s->Bind(1, id);
    Result<std::vector<Measurement>> ms = Collect<Measurement>(*s, ReadMeasurement);
    if (!ms) return ms.error();
    if (!ms->empty()) used_runs.push_back(id);
    for (const Measurement& m : *ms) points.push_back({m.thickness, m.flow_mm3_per_s, m.width});
  }
  if (points.empty()) {
    return Status::FailedPrecondition("profile '" + p->name +
                                      "' has no measurements to fit (record some first)");
  }
  FitOptions options;
  options.model = request.model;
  options.segments = request.segments;
  options.head_speed_mm_per_s = p->head_speed_mm_per_s;
  Result<FittedCurves> fitted = FitFlowCurves(points, options);
  if (!fitted) return fitted.error().WithContext("profile '" + p->name + "'");
  FitRecord fit;
  fit.uid = NewUid();
  fit.profile = p->name;
  fit.model = fitted->model;
  fit.origin = FitOrigin::kFit;
  fit.created_at = impl_->Now();
  fit.operator_name = std::string(actor);
  fit.notes = request.notes;
  fit.rms_mm = fitted->rms_mm;
  fit.points = fitted->points;
  for (size_t i = 0; i < fitted->curves.size(); ++i) {
    fit.curves.push_back({std::move(fitted->curves[i]), fitted->residuals[i]});
  }
  Result<int64_t> fit_id = impl_->InsertFit(fit, p->id, used_runs);
  if (!fit_id) return fit_id.error();
  JsonWriter d(false);
  d.BeginObject().Member("uid", fit.uid).Member("model", FlowModelKindName(fit.model));
  d.Member("points", fit.points).Member("rms_residual_mm", fitted->rms_mm);
  d.Key("runs").BeginArray();
  for (int64_t r : used_runs) d.Int(r);
  d.EndArray().EndObject();
  FDM_RETURN_IF_ERROR(impl_->Audit(actor, "store-fit", "flow_fits", *fit_id, p->id, d.str()));
  FDM_RETURN_IF_ERROR(tx->Commit());
  return impl_->LoadFit(*fit_id);
}

Result<bool> CalibrationDb::Activate(int64_t fit_id, std::string_view actor) {
  if (actor.empty()) return Status::InvalidArgument("an activation needs an operator");
  FDM_RETURN_IF_ERROR(CheckText("operator", actor, 100));
  Result<Transaction> tx = Transaction::Begin(impl_->db, Transaction::Kind::kImmediate);
  if (!tx) return tx.error();
  Result<FitRecord> fit = impl_->LoadFit(fit_id);
  if (!fit) return fit.error();
  if (fit->active) return false;
  Result<Profile> p = impl_->LoadProfile(fit->profile);
  if (!p) return p.error();
  Result<std::optional<int64_t>> previous = impl_->ActiveFitId(p->id);
  if (!previous) return previous.error();
  FDM_RETURN_IF_ERROR(impl_->InsertActivation(p->id, fit_id, actor));
  JsonWriter d(false);
  d.BeginObject().Member("fit_uid", fit->uid);
  d.Key("previous_fit_id");
  if (*previous) {
    d.Int(**previous);
  } else {
    d.Null();
  }
  d.EndObject();
  FDM_RETURN_IF_ERROR(impl_->Audit(actor, "activate", "flow_fits", fit_id, p->id, d.str()));
  FDM_RETURN_IF_ERROR(tx->Commit());
  return true;
}

Result<FitRecord> CalibrationDb::GetFit(int64_t fit_id) {
  Result<Transaction> tx = Transaction::Begin(impl_->db, Transaction::Kind::kDeferred);
  if (!tx) return tx.error();
  return impl_->LoadFit(fit_id);
}

Result<std::vector<FitRecord>> CalibrationDb::ListFits(std::string_view profile) {
  Result<Transaction> tx = Transaction::Begin(impl_->db, Transaction::Kind::kDeferred);
  if (!tx) return tx.error();
  Result<Profile> p = impl_->LoadProfile(profile);
  if (!p) return p.error();
  Result<Statement> s = impl_->Prepare("SELECT id FROM flow_fits WHERE profile_id = ? ORDER BY id");
  if (!s) return s.error();
  s->Bind(1, p->id);
  Result<std::vector<int64_t>> ids =
      Collect<int64_t>(*s, [](const Statement& st) { return st.Int(0); });
  if (!ids) return ids.error();
  std::vector<FitRecord> out;
  for (int64_t id : *ids) {
    Result<FitRecord> fit = impl_->LoadFit(id);
    if (!fit) return fit.error();
    out.push_back(std::move(*fit));
  }
  return out;
}

Result<FitRecord> CalibrationDb::ActiveFit(std::string_view profile) {
  // One read transaction: the activation and the fit it names are read from one snapshot.
  Result<Transaction> tx = Transaction::Begin(impl_->db, Transaction::Kind::kDeferred);
  if (!tx) return tx.error();
  Result<Profile> p = impl_->LoadProfile(profile);
  if (!p) return p.error();
  Result<std::optional<int64_t>> id = impl_->ActiveFitId(p->id);
  if (!id) return id.error();
  if (!*id) {
    return Status::NotFound("profile '" + p->name +
                            "' has no active fit (fit its measurements, then activate one)");
  }
  return impl_->LoadFit(**id);
}

Result<std::vector<AuditEntry>> CalibrationDb::History(const HistoryFilter& filter) {
  std::string sql = "SELECT id, at, operator, action, entity, entity_id, details FROM audit_log ";
  std::optional<int64_t> profile_id;
  if (!filter.profile.empty()) {
    Result<Profile> p = impl_->LoadProfile(filter.profile);
    if (!p) return p.error();
    profile_id = p->id;
    sql += "WHERE profile_id = ? ";
  }
  sql += "ORDER BY id DESC LIMIT ?";
  Result<Statement> s = impl_->Prepare(sql);
  if (!s) return s.error();
  int i = 1;
  if (profile_id) s->Bind(i++, *profile_id);
  s->Bind(i, filter.limit > 0 ? filter.limit : -1);
  return Collect<AuditEntry>(*s, [](const Statement& st) {
    return AuditEntry{st.Int(0),  st.Text(1),        st.Text(2), st.Text(3),
                      st.Text(4), st.OptionalInt(5), st.Text(6)};
  });
}

Result<ExchangeDocument> CalibrationDb::Export(std::string_view profile) {
  Result<Transaction> tx = Transaction::Begin(impl_->db, Transaction::Kind::kDeferred);
  if (!tx) return tx.error();
  Result<Profile> p = impl_->LoadProfile(profile);
  if (!p) return p.error();
  ExchangeDocument doc;
  doc.machine = p->machine;
  doc.material = p->material;
  doc.nozzle = p->nozzle;
  doc.profile = {p->name,        p->machine.name, p->material.name,       p->nozzle.name,
                 p->liquefier_c, p->chamber_c,    p->head_speed_mm_per_s, p->style};
  Result<std::vector<CalibrationRun>> runs = ListRuns(profile);
  if (!runs) return runs.error();
  for (CalibrationRun& run : *runs) {
    Result<std::vector<Measurement>> ms = ListMeasurements(run.id);
    if (!ms) return ms.error();
    doc.runs.push_back({std::move(run), std::move(*ms)});
  }
  Result<std::vector<FitRecord>> fits = ListFits(profile);
  if (!fits) return fits.error();
  doc.fits = std::move(*fits);
  return doc;
}

Result<ImportSummary> CalibrationDb::Import(const ExchangeDocument& doc, std::string_view actor) {
  if (actor.empty()) return Status::InvalidArgument("an import needs an operator");
  FDM_RETURN_IF_ERROR(CheckMachine(doc.machine));
  FDM_RETURN_IF_ERROR(CheckMaterial(doc.material));
  FDM_RETURN_IF_ERROR(CheckNozzle(doc.nozzle));
  FDM_RETURN_IF_ERROR(CheckProfile(doc.profile, doc.machine));
  if (doc.profile.machine != doc.machine.name || doc.profile.material != doc.material.name ||
      doc.profile.nozzle != doc.nozzle.name) {
    return Status::InvalidArgument(
        "the profile names a machine, material or nozzle the file "
        "does not describe");
  }
  ImportSummary sum;
  Impl& im = *impl_;
  Result<Transaction> tx = Transaction::Begin(im.db, Transaction::Kind::kImmediate);
  if (!tx) return tx.error();

  Result<Profile> profile = im.ImportReference(doc, actor, sum);
  if (!profile) return profile.error();
  std::map<std::string, int64_t> run_ids;
  FDM_RETURN_IF_ERROR(im.ImportRuns(doc, *profile, actor, sum, run_ids));
  FDM_RETURN_IF_ERROR(im.ImportFits(doc, *profile, run_ids, sum));
  JsonWriter d(false);
  d.BeginObject().Member("runs_added", sum.runs_added).Member("runs_skipped", sum.runs_skipped);
  d.Member("measurements_added", sum.measurements_added).Member("fits_added", sum.fits_added);
  d.Member("fits_skipped", sum.fits_skipped).EndObject();
  FDM_RETURN_IF_ERROR(im.Audit(actor, "import", "profiles", profile->id, profile->id, d.str()));
  FDM_RETURN_IF_ERROR(tx->Commit());
  return sum;
}

}  // namespace fdm::calibdb
