#include "database_impl.h"

#include "fdm/calibdb/defaults.h"
#include "rows.h"
#include "validate.h"

namespace fdm::calibdb {

using sql::Statement;
using sql::Transaction;

std::string CalibrationDb::Impl::Now() const {
  return FormatTime(clock ? clock() : std::chrono::system_clock::now());
}

Status CalibrationDb::Impl::RequireWritable() const {
  if (!read_only) return Status::Ok();
  return Status::FailedPrecondition(path + ": opened read only");
}

Status CalibrationDb::Impl::Audit(std::string_view actor, std::string_view action,
                                  std::string_view entity, std::optional<int64_t> entity_id,
                                  std::optional<int64_t> profile_id, std::string_view details) {
  FDM_ASSIGN_OR_RETURN(
      Statement s,
      Prepare("INSERT INTO audit_log (at, operator, action, entity, entity_id, profile_id, "
              "details) VALUES (?, ?, ?, ?, ?, ?, ?)"));
  s.Bind(1, Now()).Bind(2, actor).Bind(3, action).Bind(4, entity).Bind(5, entity_id);
  s.Bind(6, profile_id).Bind(7, details);
  return s.Run();
}

std::string CalibrationDb::Impl::NameDetails(std::string_view name) {
  JsonWriter d(false);
  d.BeginObject().Member("name", name).EndObject();
  return d.str();
}

Result<std::optional<int64_t>> CalibrationDb::Impl::FindId(std::string_view table,
                                                           std::string_view name) {
  FDM_ASSIGN_OR_RETURN(Statement s,
                       Prepare("SELECT id FROM " + std::string(table) + " WHERE name = ?"));
  s.Bind(1, name);
  FDM_ASSIGN_OR_RETURN(const bool row, s.Step());
  if (!row) return std::optional<int64_t>();
  return std::optional<int64_t>(s.Int(0));
}

Result<Profile> CalibrationDb::Impl::LoadProfile(std::string_view name) {
  FDM_ASSIGN_OR_RETURN(Statement s, Prepare(std::string(kProfileSelect) + "WHERE p.name = ?"));
  s.Bind(1, name);
  FDM_ASSIGN_OR_RETURN(const bool row, s.Step());
  if (!row) return Status::NotFound(UnknownProfileMessage(name));
  return ReadProfile(s);
}

std::string CalibrationDb::Impl::UnknownProfileMessage(std::string_view name) {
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

Result<Machine> CalibrationDb::Impl::LoadMachine(std::string_view name) {
  return LoadByName<Machine>(
      kMachineSelect, [](const Statement& st) { return ReadMachine(st, 0); }, kMachines, name);
}

Result<Nozzle> CalibrationDb::Impl::LoadNozzle(std::string_view name) {
  return LoadByName<Nozzle>(
      kNozzleSelect, [](const Statement& st) { return ReadNozzle(st, 0); }, kNozzles, name);
}

Result<Material> CalibrationDb::Impl::LoadMaterial(std::string_view name) {
  return LoadByName<Material>(kMaterialSelect, ReadMaterial, kMaterials, name);
}

Result<CalibrationRun> CalibrationDb::Impl::LoadRun(int64_t id) {
  FDM_ASSIGN_OR_RETURN(Statement s, Prepare(std::string(kRunSelect) + "WHERE r.id = ?"));
  s.Bind(1, id);
  FDM_ASSIGN_OR_RETURN(const bool row, s.Step());
  if (!row) return Status::NotFound("no calibration run " + std::to_string(id));
  return ReadRun(s);
}

Result<std::vector<Measurement>> CalibrationDb::Impl::LoadMeasurements(int64_t run_id) {
  FDM_ASSIGN_OR_RETURN(
      Statement s, Prepare(std::string(kMeasurementSelect) + "WHERE m.run_id = ? ORDER BY m.id"));
  s.Bind(1, run_id);
  return Collect<Measurement>(s, ReadMeasurement);
}

Result<int64_t> CalibrationDb::Impl::InsertMachine(const Machine& m) {
  FDM_ASSIGN_OR_RETURN(
      Statement s,
      Prepare("INSERT INTO machines (name, model, envelope_x_mm, envelope_y_mm, envelope_z_mm, "
              "max_liquefier_c, max_chamber_c) VALUES (?, ?, ?, ?, ?, ?, ?)"));
  s.Bind(1, m.name).Bind(2, m.model).Bind(3, m.envelope_x.mm()).Bind(4, m.envelope_y.mm());
  s.Bind(5, m.envelope_z.mm()).Bind(6, m.max_liquefier_c).Bind(7, m.max_chamber_c);
  FDM_RETURN_IF_ERROR(s.Run());
  return db.LastInsertRowId();
}

Result<int64_t> CalibrationDb::Impl::InsertMaterial(const Material& m) {
  FDM_ASSIGN_OR_RETURN(Statement s,
                       Prepare("INSERT INTO materials (name, description) VALUES (?, ?)"));
  s.Bind(1, m.name).Bind(2, m.description);
  FDM_RETURN_IF_ERROR(s.Run());
  return db.LastInsertRowId();
}

Result<int64_t> CalibrationDb::Impl::InsertNozzle(const Nozzle& n) {
  FDM_ASSIGN_OR_RETURN(
      Statement s,
      Prepare("INSERT INTO nozzles (name, tip_diameter_mm, min_layer_mm, max_layer_mm, "
              "min_road_width_mm, max_road_width_mm) VALUES (?, ?, ?, ?, ?, ?)"));
  s.Bind(1, n.name).Bind(2, n.tip_diameter.mm()).Bind(3, n.min_layer.mm());
  s.Bind(4, n.max_layer.mm()).Bind(5, n.min_road_width.mm()).Bind(6, n.max_road_width.mm());
  FDM_RETURN_IF_ERROR(s.Run());
  return db.LastInsertRowId();
}

Result<int64_t> CalibrationDb::Impl::InsertProfile(const ProfileSpec& spec,
                                                   std::string_view actor) {
  FDM_ASSIGN_OR_RETURN(const Machine machine, LoadMachine(spec.machine));
  FDM_RETURN_IF_ERROR(CheckProfile(spec, machine).WithContext("profile '" + spec.name + "'"));
  FDM_ASSIGN_OR_RETURN(const Material material, LoadMaterial(spec.material));
  FDM_ASSIGN_OR_RETURN(const Nozzle nozzle, LoadNozzle(spec.nozzle));
  FDM_ASSIGN_OR_RETURN(const std::optional<int64_t> existing, FindId("profiles", spec.name));
  if (existing) return Status::InvalidArgument("a profile named '" + spec.name + "' exists");
  FDM_ASSIGN_OR_RETURN(
      Statement s,
      Prepare("INSERT INTO profiles (name, machine_id, material_id, nozzle_id, liquefier_c, "
              "chamber_c, head_speed_mm_per_s, build_style, created_at) "
              "VALUES (?,?,?,?,?,?,?,?,?)"));
  s.Bind(1, spec.name).Bind(2, machine.id).Bind(3, material.id).Bind(4, nozzle.id);
  s.Bind(5, spec.liquefier_c).Bind(6, spec.chamber_c).Bind(7, spec.head_speed_mm_per_s);
  s.Bind(8, BuildStyleName(spec.style)).Bind(9, Now());
  FDM_RETURN_IF_ERROR(s.Run());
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

Result<int64_t> CalibrationDb::Impl::InsertRun(const CalibrationRun& r, int64_t profile_id) {
  FDM_ASSIGN_OR_RETURN(
      Statement s,
      Prepare("INSERT INTO calibration_runs (uid, profile_id, created_at, operator, liquefier_c, "
              "chamber_c, build_style, flow_setting, notes) VALUES (?,?,?,?,?,?,?,?,?)"));
  s.Bind(1, r.uid).Bind(2, profile_id).Bind(3, r.created_at).Bind(4, r.operator_name);
  s.Bind(5, r.parameters.liquefier_c).Bind(6, r.parameters.chamber_c);
  s.Bind(7, BuildStyleName(r.parameters.style)).Bind(8, FlowSettingName(r.parameters.flow));
  s.Bind(9, r.notes);
  FDM_RETURN_IF_ERROR(s.Run());
  return db.LastInsertRowId();
}

Result<std::vector<int64_t>> CalibrationDb::Impl::InsertMeasurements(
    int64_t run_id, const std::vector<Measurement>& ms, std::string_view actor) {
  FDM_ASSIGN_OR_RETURN(
      Statement s, Prepare("INSERT INTO measurements (run_id, layer_thickness_mm, flow_mm3_per_s, "
                           "road_width_mm, position, z_mm, quality, measured_at, operator) "
                           "VALUES (?,?,?,?,?,?,?,?,?)"));
  const std::string now = Now();
  std::vector<int64_t> ids;
  for (const Measurement& m : ms) {
    s.Bind(1, run_id).Bind(2, m.thickness.mm()).Bind(3, m.flow_mm3_per_s);
    s.Bind(4, m.width.mm()).Bind(5, m.position);
    s.Bind(6, m.z ? std::optional<double>(m.z->mm()) : std::nullopt).Bind(7, m.quality);
    s.Bind(8, m.measured_at.empty() ? now : m.measured_at);
    s.Bind(9, m.operator_name.empty() ? std::string(actor) : m.operator_name);
    FDM_RETURN_IF_ERROR(s.Run());
    ids.push_back(db.LastInsertRowId());
  }
  return ids;
}

Status CalibrationDb::Impl::InsertWithdrawal(int64_t measurement_id, const Withdrawal& w) {
  FDM_ASSIGN_OR_RETURN(
      Statement s,
      Prepare("INSERT INTO measurement_withdrawals (measurement_id, withdrawn_at, operator, "
              "reason) VALUES (?, ?, ?, ?)"));
  s.Bind(1, measurement_id).Bind(2, w.at).Bind(3, w.operator_name).Bind(4, w.reason);
  return s.Run();
}

Result<int64_t> CalibrationDb::Impl::InsertFit(const FitRecord& fit, int64_t profile_id,
                                               const std::vector<int64_t>& run_ids) {
  FDM_ASSIGN_OR_RETURN(
      Statement f,
      Prepare("INSERT INTO flow_fits (uid, profile_id, model, origin, created_at, operator, "
              "notes, rms_residual_mm, points) VALUES (?,?,?,?,?,?,?,?,?)"));
  f.Bind(1, fit.uid).Bind(2, profile_id).Bind(3, FlowModelKindName(fit.model));
  f.Bind(4, FitOriginName(fit.origin)).Bind(5, fit.created_at).Bind(6, fit.operator_name);
  f.Bind(7, fit.notes).Bind(8, fit.rms_mm).Bind(9, fit.points);
  FDM_RETURN_IF_ERROR(f.Run());
  const int64_t fit_id = db.LastInsertRowId();
  FDM_ASSIGN_OR_RETURN(
      Statement c,
      Prepare("INSERT INTO flow_curves (fit_id, layer_thickness_mm, min_width_mm, max_width_mm, "
              "k0, k1_per_mm, c0_mm, c1, rms_residual_mm, max_residual_mm, points) "
              "VALUES (?,?,?,?,?,?,?,?,?,?,?)"));
  FDM_ASSIGN_OR_RETURN(Statement k, Prepare("INSERT INTO curve_knots (curve_id, idx, "
                                            "flow_mm3_per_s, road_width_mm) VALUES (?,?,?,?)"));
  for (const StoredCurve& sc : fit.curves) {
    const FlowCurve& curve = sc.curve;
    c.Bind(1, fit_id).Bind(2, curve.thickness().mm()).Bind(3, curve.min_width().mm());
    c.Bind(4, curve.max_width().mm());
    if (curve.kind() == FlowModelKind::kContinuous) {
      const ContinuousCoefficients& co = curve.coefficients();
      c.Bind(5, co.k0).Bind(6, co.k1_per_mm).Bind(7, co.c0_mm).Bind(8, co.c1);
    } else {
      c.BindNull(5).BindNull(6).BindNull(7).BindNull(8);
    }
    if (sc.residual) {
      c.Bind(9, sc.residual->rms_mm).Bind(10, sc.residual->max_abs_mm);
      c.Bind(11, sc.residual->points);
    } else {
      c.BindNull(9).BindNull(10).Bind(11, 0);
    }
    FDM_RETURN_IF_ERROR(c.Run());
    const int64_t curve_id = db.LastInsertRowId();
    for (size_t i = 0; i < curve.knots().size(); ++i) {
      k.Bind(1, curve_id).Bind(2, static_cast<int64_t>(i));
      k.Bind(3, curve.knots()[i].flow_mm3_per_s).Bind(4, curve.knots()[i].width_mm);
      FDM_RETURN_IF_ERROR(k.Run());
    }
  }
  FDM_ASSIGN_OR_RETURN(Statement r, Prepare("INSERT INTO fit_runs (fit_id, run_id) VALUES (?, ?)"));
  for (int64_t run : run_ids) {
    r.Bind(1, fit_id).Bind(2, run);
    FDM_RETURN_IF_ERROR(r.Run());
  }
  return fit_id;
}

Status CalibrationDb::Impl::InsertActivation(int64_t profile_id, int64_t fit_id,
                                             std::string_view actor) {
  FDM_ASSIGN_OR_RETURN(Statement s,
                       Prepare("INSERT INTO activations (profile_id, fit_id, activated_at, "
                               "operator) VALUES (?, ?, ?, ?)"));
  s.Bind(1, profile_id).Bind(2, fit_id).Bind(3, Now()).Bind(4, actor);
  return s.Run();
}

Result<std::optional<int64_t>> CalibrationDb::Impl::ActiveFitId(int64_t profile_id) {
  FDM_ASSIGN_OR_RETURN(
      Statement s,
      Prepare("SELECT fit_id FROM activations WHERE profile_id = ? ORDER BY id DESC LIMIT 1"));
  s.Bind(1, profile_id);
  FDM_ASSIGN_OR_RETURN(const bool row, s.Step());
  if (!row) return std::optional<int64_t>();
  return std::optional<int64_t>(s.Int(0));
}

Result<std::vector<StoredCurve>> CalibrationDb::Impl::LoadCurves(int64_t fit_id,
                                                                 double head_speed) {
  FDM_ASSIGN_OR_RETURN(
      Statement c,
      Prepare("SELECT id, layer_thickness_mm, min_width_mm, max_width_mm, k0, k1_per_mm, c0_mm, "
              "c1, rms_residual_mm, max_residual_mm, points FROM flow_curves WHERE fit_id = ? "
              "ORDER BY layer_thickness_mm"));
  FDM_ASSIGN_OR_RETURN(Statement k, Prepare("SELECT flow_mm3_per_s, road_width_mm FROM "
                                            "curve_knots WHERE curve_id = ? ORDER BY idx"));
  c.Bind(1, fit_id);
  std::vector<StoredCurve> out;
  for (;;) {
    FDM_ASSIGN_OR_RETURN(const bool row, c.Step());
    if (!row) return out;
    const Length h = Length::Mm(c.Double(1));
    const Length lo = Length::Mm(c.Double(2)), hi = Length::Mm(c.Double(3));
    Result<FlowCurve> curve = Status::Internal("unset");
    if (!c.IsNull(4)) {
      ContinuousCoefficients co{c.Double(4), c.Double(5), c.Double(6), c.Double(7)};
      curve = FlowCurve::Continuous(h, head_speed, co, lo, hi);
    } else {
      k.Reset();
      k.Bind(1, c.Int(0));
      FDM_ASSIGN_OR_RETURN(std::vector<FlowKnot> knots,
                           Collect<FlowKnot>(k, [](const Statement& s) {
                             return FlowKnot{s.Double(0), s.Double(1)};
                           }));
      curve = FlowCurve::PiecewiseLog(h, head_speed, std::move(knots), lo, hi);
    }
    if (!curve) {
      return Status::DataError("fit " + std::to_string(fit_id) +
                               " holds a curve that is not valid: " + curve.error().message());
    }
    std::optional<CurveResidual> residual;
    if (!c.IsNull(8)) {
      residual = CurveResidual{h, static_cast<int>(c.Int(10)), c.Double(8), c.Double(9)};
    }
    out.push_back({std::move(*curve), residual});
  }
}

Result<FitRecord> CalibrationDb::Impl::LoadFit(int64_t fit_id) {
  FDM_ASSIGN_OR_RETURN(
      Statement f,
      Prepare("SELECT f.id, f.uid, p.name, f.model, f.origin, f.created_at, f.operator, f.notes, "
              "f.rms_residual_mm, f.points, p.head_speed_mm_per_s, p.id FROM flow_fits f "
              "JOIN profiles p ON p.id = f.profile_id WHERE f.id = ?"));
  f.Bind(1, fit_id);
  FDM_ASSIGN_OR_RETURN(const bool row, f.Step());
  if (!row) return Status::NotFound("no fit " + std::to_string(fit_id));
  FitRecord fit;
  fit.id = f.Int(0);
  fit.uid = f.Text(1);
  fit.profile = f.Text(2);
  FDM_ASSIGN_OR_RETURN(fit.model, StoredEnum(ParseFlowModelKind, "flow_fits.model", f.Text(3)));
  FDM_ASSIGN_OR_RETURN(fit.origin, StoredEnum(ParseFitOrigin, "flow_fits.origin", f.Text(4)));
  fit.created_at = f.Text(5);
  fit.operator_name = f.Text(6);
  fit.notes = f.Text(7);
  fit.rms_mm = f.OptionalDouble(8);
  fit.points = f.Int(9);
  const double head_speed = f.Double(10);
  const int64_t profile_id = f.Int(11);
  FDM_ASSIGN_OR_RETURN(fit.curves, LoadCurves(fit_id, head_speed));
  FDM_ASSIGN_OR_RETURN(Statement r,
                       Prepare("SELECT r.uid FROM fit_runs fr JOIN calibration_runs r ON "
                               "r.id = fr.run_id WHERE fr.fit_id = ? ORDER BY r.id"));
  r.Bind(1, fit_id);
  FDM_ASSIGN_OR_RETURN(fit.run_uids,
                       Collect<std::string>(r, [](const Statement& s) { return s.Text(0); }));
  FDM_ASSIGN_OR_RETURN(const std::optional<int64_t> active, ActiveFitId(profile_id));
  fit.active = active && *active == fit_id;
  return fit;
}

Status CalibrationDb::Impl::SeedDefaultsIfMissing(std::string_view actor) {
  FDM_ASSIGN_OR_RETURN(Transaction tx, Transaction::Begin(db, Transaction::Kind::kImmediate));
  FDM_ASSIGN_OR_RETURN(const int64_t machines, db.QueryInt("SELECT count(*) FROM machines"));
  if (machines > 0) return tx.Commit();  // seeded already, or by another process
  FDM_RETURN_IF_ERROR(InsertMachine(DefaultMachine()));
  FDM_RETURN_IF_ERROR(InsertMaterial(DefaultMaterial()));
  FDM_RETURN_IF_ERROR(InsertNozzle(DefaultNozzle()));
  FDM_ASSIGN_OR_RETURN(const int64_t profile_id, InsertProfile(DefaultProfileSpec(), actor));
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
  FDM_ASSIGN_OR_RETURN(const int64_t fit_id, InsertFit(fit, profile_id, {}));
  FDM_RETURN_IF_ERROR(InsertActivation(profile_id, fit_id, actor));
  JsonWriter d(false);
  d.BeginObject().Member("fit_uid", kDefaultFitUid).EndObject();
  FDM_RETURN_IF_ERROR(Audit(actor, "seed-defaults", "flow_fits", fit_id, profile_id, d.str()));
  return tx.Commit();
}

}  // namespace fdm::calibdb
