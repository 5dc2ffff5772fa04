#include "fdm/calibdb/database.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>

#include "database_file.h"
#include "database_impl.h"
#include "fdm/calibdb/calibration_block.h"
#include "fdm/calibdb/residuals.h"
#include "fdm/calibdb/stored_flow_model.h"
#include "fdm/sqlite/sqlite.h"
#include "rows.h"
#include "schema.h"
#include "validate.h"

namespace fdm::calibdb {

using sql::Statement;
using sql::Transaction;

namespace {

Status CheckActor(std::string_view actor, std::string_view what) {
  if (actor.empty()) return Status::InvalidArgument(std::string(what) + " needs an operator");
  return CheckText("operator", actor, 100);
}

// The connection a reader uses. Where SQLite would create the -wal and -shm files of a WAL
// database and this process could leave them unusable for the owner (it is not the owner, or
// cannot write the folder), the file is opened `immutable` instead: no lock, no side file. That
// is sound because a writer keeps both files for as long as the database lives (PERSIST_WAL),
// so their absence means no writer has had the file open since it was last closed, and the
// closing writer's checkpoint put every committed change into the main file.
Result<sql::Connection> OpenReader(const std::string& path, const DatabaseFile& file) {
  if (file.wal_mode && !file.wal_files && !file.reader_may_create_wal_files) {
    return sql::Connection::Open(SqliteFileUri(path, "immutable=1"),
                                 SQLITE_OPEN_READONLY | SQLITE_OPEN_URI);
  }
  return sql::Connection::Open(path, SQLITE_OPEN_READONLY);
}

Status Uninitialised(const std::string& path, DatabaseFile::Kind kind) {
  return Status::NotFound(kind == DatabaseFile::Kind::kMissing
                              ? path + ": no such calibration database"
                              : path + ": an empty file, not a calibration database yet");
}

// A writer's connection: WAL, durable commits, and side files that outlive it.
Status SetUpWriter(sql::Connection& db) {
  FDM_ASSIGN_OR_RETURN(const std::string mode, db.QueryText("PRAGMA journal_mode = WAL"));
  if (mode != "wal") {
    return Status::IoError("cannot switch the database to WAL mode (got '" + mode + "')");
  }
  // The -wal and -shm files stay when the last connection closes, so a reader never has to
  // create them (see OpenReader); SQLite gives them the database file's owner and mode.
  // A journal size limit makes the last writer to close truncate the kept -wal to zero bytes
  // after its checkpoint, so the next open has no stale frames to recover and copy again.
  int persist = 1;
  sqlite3_file_control(db.get(), "main", SQLITE_FCNTL_PERSIST_WAL, &persist);
  FDM_RETURN_IF_ERROR(db.Exec("PRAGMA journal_size_limit = 4194304"));
  return db.Exec("PRAGMA synchronous = FULL");
}

}  // namespace

Status CalibrationDb::Impl::MigrateAndSeed(int target, bool seed, std::string_view actor) {
  // Migration and defaults are one transaction: a process killed halfway leaves the file as it
  // found it. The version is read inside it: another process may have migrated meanwhile.
  FDM_ASSIGN_OR_RETURN(Transaction tx, Transaction::Begin(db, Transaction::Kind::kImmediate));
  FDM_ASSIGN_OR_RETURN(const int found, ReadSchemaVersion(db));
  if (found < target) FDM_RETURN_IF_ERROR(Migrate(db, found, target, Now(), actor));
  version = std::max(found, target);
  if (seed && version == kCurrentSchemaVersion) {
    FDM_RETURN_IF_ERROR(SeedDefaultsIfMissing(actor).WithContext("storing the defaults"));
  }
  return tx.Commit();
}

CalibrationDb::CalibrationDb(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
CalibrationDb::CalibrationDb(CalibrationDb&&) noexcept = default;
CalibrationDb& CalibrationDb::operator=(CalibrationDb&&) noexcept = default;
CalibrationDb::~CalibrationDb() = default;

const std::string& CalibrationDb::path() const { return impl_->path; }
int CalibrationDb::schema_version() const { return impl_->version; }

Result<CalibrationDb> CalibrationDb::Open(const std::string& path, const OpenOptions& options) {
  const int target = options.schema_version < 0 ? kCurrentSchemaVersion : options.schema_version;
  if (target > kCurrentSchemaVersion) {
    return Status::InvalidArgument(fmt::format("schema version {} does not exist (current is {})",
                                               target, kCurrentSchemaVersion));
  }
  // What the file is, before anything could change it.
  FDM_ASSIGN_OR_RETURN(const DatabaseFile file, InspectDatabaseFile(path));
  const bool create = options.mode == OpenMode::kCreate;
  if (file.kind != DatabaseFile::Kind::kCalibration && !create) {
    return Uninitialised(path, file.kind);
  }
  auto ctx = [&](const Status& s) { return s.WithContext(path); };
  auto impl = std::make_unique<Impl>();
  impl->path = path;
  impl->clock = options.clock;
  impl->read_only = options.mode == OpenMode::kReadOnly;
  Result<sql::Connection> conn =
      impl->read_only
          ? OpenReader(path, file)
          : sql::Connection::Open(path, SQLITE_OPEN_READWRITE | (create ? SQLITE_OPEN_CREATE : 0));
  if (!conn) return ctx(conn.error());
  impl->db = std::move(*conn);
  sql::Connection& db = impl->db;
  sqlite3_busy_timeout(db.get(), static_cast<int>(options.busy_timeout.count()));
  // SQLite's own view (the WAL may hold more than the header showed), still only reading.
  Result<int> found = ReadSchemaVersion(db);
  if (!found) return ctx(found.error());
  if (*found > kCurrentSchemaVersion) {
    return Status::FailedPrecondition(fmt::format(
        "{}: the database has schema version {}, newer than this program's {}; use a newer "
        "fdmctl",
        path, *found, kCurrentSchemaVersion));
  }
  if (*found == 0 && !create) return Uninitialised(path, DatabaseFile::Kind::kEmpty);
  if (impl->read_only) {
    if (*found < target) {
      return Status::FailedPrecondition(fmt::format(
          "{}: schema version {} is older than this program's {}; open it once for writing "
          "(fdmctl calib init) to migrate it",
          path, *found, target));
    }
    impl->version = *found;
    return CalibrationDb(std::move(impl));
  }

  if (Status s = SetUpWriter(db); !s.ok()) return ctx(s);
  // PRAGMA foreign_keys is ignored inside a transaction, so it is switched around it.
  if (Status s = db.Exec("PRAGMA foreign_keys = OFF"); !s.ok()) return ctx(s);
  if (Status s = impl->MigrateAndSeed(target, create && options.seed_defaults, options.actor);
      !s.ok()) {
    return ctx(s);
  }
  if (Status s = db.Exec("PRAGMA foreign_keys = ON"); !s.ok()) return ctx(s);
  return CalibrationDb(std::move(impl));
}

Result<int64_t> CalibrationDb::AddMachine(const Machine& machine, std::string_view actor) {
  return impl_->AddReference(kMachines, machine, CheckMachine(machine), &Impl::InsertMachine,
                             actor);
}

Result<int64_t> CalibrationDb::AddMaterial(const Material& material, std::string_view actor) {
  return impl_->AddReference(kMaterials, material, CheckMaterial(material), &Impl::InsertMaterial,
                             actor);
}

Result<int64_t> CalibrationDb::AddNozzle(const Nozzle& nozzle, std::string_view actor) {
  return impl_->AddReference(kNozzles, nozzle, CheckNozzle(nozzle), &Impl::InsertNozzle, actor);
}

Result<std::vector<Machine>> CalibrationDb::ListMachines() {
  FDM_ASSIGN_OR_RETURN(Statement s, impl_->Prepare(std::string(kMachineSelect) + "ORDER BY name"));
  return Collect<Machine>(s, [](const Statement& st) { return ReadMachine(st, 0); });
}

Result<std::vector<Material>> CalibrationDb::ListMaterials() {
  FDM_ASSIGN_OR_RETURN(Statement s, impl_->Prepare(std::string(kMaterialSelect) + "ORDER BY name"));
  return Collect<Material>(s, ReadMaterial);
}

Result<std::vector<Nozzle>> CalibrationDb::ListNozzles() {
  FDM_ASSIGN_OR_RETURN(Statement s, impl_->Prepare(std::string(kNozzleSelect) + "ORDER BY name"));
  return Collect<Nozzle>(s, [](const Statement& st) { return ReadNozzle(st, 0); });
}

Result<Profile> CalibrationDb::AddProfile(const ProfileSpec& spec, std::string_view actor) {
  FDM_RETURN_IF_ERROR(impl_->RequireWritable());
  FDM_RETURN_IF_ERROR(CheckName("profile name", spec.name));
  FDM_ASSIGN_OR_RETURN(Transaction tx,
                       Transaction::Begin(impl_->db, Transaction::Kind::kImmediate));
  FDM_RETURN_IF_ERROR(impl_->InsertProfile(spec, actor));
  FDM_RETURN_IF_ERROR(tx.Commit());
  return impl_->LoadProfile(spec.name);
}

Result<std::vector<Profile>> CalibrationDb::ListProfiles() {
  FDM_ASSIGN_OR_RETURN(Statement s,
                       impl_->Prepare(std::string(kProfileSelect) + "ORDER BY p.name"));
  return Collect<Profile>(s, ReadProfile);
}

Result<Profile> CalibrationDb::GetProfile(std::string_view name) {
  return impl_->LoadProfile(name);
}

Result<CalibrationRun> CalibrationDb::CreateRun(std::string_view profile, FlowSetting flow,
                                                std::string_view actor, std::string_view notes) {
  FDM_RETURN_IF_ERROR(impl_->RequireWritable());
  FDM_RETURN_IF_ERROR(CheckActor(actor, "a calibration run"));
  FDM_RETURN_IF_ERROR(CheckText("notes", notes));
  FDM_ASSIGN_OR_RETURN(Transaction tx,
                       Transaction::Begin(impl_->db, Transaction::Kind::kImmediate));
  FDM_ASSIGN_OR_RETURN(const Profile p, impl_->LoadProfile(profile));
  CalibrationRun run;
  run.uid = NewUid();
  run.profile = p.name;
  run.created_at = impl_->Now();
  run.operator_name = std::string(actor);
  run.parameters = {p.liquefier_c, p.chamber_c, p.style, flow};
  run.notes = std::string(notes);
  FDM_ASSIGN_OR_RETURN(run.id, impl_->InsertRun(run, p.id));
  JsonWriter d(false);
  d.BeginObject().Member("uid", run.uid);
  d.Member("parameter_set", FormatParameterSet(run.parameters)).EndObject();
  FDM_RETURN_IF_ERROR(impl_->Audit(actor, "create-run", "calibration_runs", run.id, p.id, d.str()));
  FDM_RETURN_IF_ERROR(tx.Commit());
  return run;
}

Result<CalibrationRun> CalibrationDb::GetRun(int64_t run_id) { return impl_->LoadRun(run_id); }

Result<std::vector<CalibrationRun>> CalibrationDb::ListRuns(std::string_view profile) {
  FDM_ASSIGN_OR_RETURN(const Profile p, impl_->LoadProfile(profile));
  FDM_ASSIGN_OR_RETURN(Statement s, impl_->Prepare(std::string(kRunSelect) +
                                                   "WHERE r.profile_id = ? ORDER BY r.id"));
  s.Bind(1, p.id);
  return Collect<CalibrationRun>(s, ReadRun);
}

Result<std::vector<int64_t>> CalibrationDb::AddMeasurements(
    int64_t run_id, const std::vector<Measurement>& measurements, std::string_view actor) {
  return AddMeasurements(run_id, measurements, actor, [&](size_t i) {
    return measurements.size() == 1
               ? std::string()
               : fmt::format("measurement {} of {}", i + 1, measurements.size());
  });
}

Result<std::vector<int64_t>> CalibrationDb::AddMeasurements(
    int64_t run_id, const std::vector<Measurement>& measurements, std::string_view actor,
    const std::function<std::string(size_t)>& describe) {
  FDM_RETURN_IF_ERROR(impl_->RequireWritable());
  if (measurements.empty()) return Status::InvalidArgument("no measurements to add");
  FDM_RETURN_IF_ERROR(CheckActor(actor, "measurements"));
  FDM_ASSIGN_OR_RETURN(Transaction tx,
                       Transaction::Begin(impl_->db, Transaction::Kind::kImmediate));
  FDM_ASSIGN_OR_RETURN(const CalibrationRun run, impl_->LoadRun(run_id));
  FDM_ASSIGN_OR_RETURN(const Profile profile, impl_->LoadProfile(run.profile));
  // Each thickness is stored as the block layer it stands for, not as typed, so 0.19mm and
  // 0.0075in are one thickness for every later fit.
  std::vector<Measurement> stored = measurements;
  for (size_t i = 0; i < stored.size(); ++i) {
    Status s = CheckMeasurement(stored[i], profile.nozzle);
    if (s.ok()) s = CheckMeasuredWidth(stored[i], profile.nozzle);
    if (!s.ok()) {
      const std::string where = describe(i);
      return where.empty() ? s : s.WithContext(where);
    }
    stored[i].thickness = *BlockLayerFor(stored[i].thickness);
  }
  FDM_ASSIGN_OR_RETURN(std::vector<int64_t> ids, impl_->InsertMeasurements(run_id, stored, actor));
  JsonWriter d(false);
  d.BeginObject().Member("run_uid", run.uid).Member("count", static_cast<int64_t>(ids.size()));
  d.Member("first_id", ids.front()).Member("last_id", ids.back()).EndObject();
  FDM_RETURN_IF_ERROR(
      impl_->Audit(actor, "add-measurements", "calibration_runs", run_id, profile.id, d.str()));
  FDM_RETURN_IF_ERROR(tx.Commit());
  return ids;
}

Result<std::vector<Measurement>> CalibrationDb::ListMeasurements(int64_t run_id) {
  FDM_ASSIGN_OR_RETURN(Transaction tx, Transaction::Begin(impl_->db, Transaction::Kind::kDeferred));
  FDM_RETURN_IF_ERROR(impl_->LoadRun(run_id));
  return impl_->LoadMeasurements(run_id);
}

Result<bool> CalibrationDb::WithdrawMeasurement(int64_t measurement_id, std::string_view reason,
                                                std::string_view actor) {
  FDM_RETURN_IF_ERROR(impl_->RequireWritable());
  FDM_RETURN_IF_ERROR(CheckActor(actor, "a withdrawal"));
  if (reason.empty()) return Status::InvalidArgument("a withdrawal needs a reason");
  FDM_RETURN_IF_ERROR(CheckText("reason", reason, 1000));
  FDM_ASSIGN_OR_RETURN(Transaction tx,
                       Transaction::Begin(impl_->db, Transaction::Kind::kImmediate));
  FDM_ASSIGN_OR_RETURN(Statement s,
                       impl_->Prepare(std::string(kMeasurementSelect) + "WHERE m.id = ?"));
  s.Bind(1, measurement_id);
  FDM_ASSIGN_OR_RETURN(
      const Measurement m,
      One<Measurement>(s, ReadMeasurement, "no measurement " + std::to_string(measurement_id)));
  if (m.withdrawal) return false;
  FDM_ASSIGN_OR_RETURN(const CalibrationRun run, impl_->LoadRun(m.run_id));
  FDM_ASSIGN_OR_RETURN(const Profile profile, impl_->LoadProfile(run.profile));
  FDM_RETURN_IF_ERROR(impl_->InsertWithdrawal(
      measurement_id, {impl_->Now(), std::string(actor), std::string(reason)}));
  JsonWriter d(false);
  d.BeginObject().Member("run_uid", run.uid).Member("reason", reason).EndObject();
  FDM_RETURN_IF_ERROR(impl_->Audit(actor, "withdraw-measurement", "measurements", measurement_id,
                                   profile.id, d.str()));
  FDM_RETURN_IF_ERROR(tx.Commit());
  return true;
}

Result<FitRecord> CalibrationDb::Fit(std::string_view profile, const FitRequest& request,
                                     std::string_view actor) {
  FDM_RETURN_IF_ERROR(impl_->RequireWritable());
  FDM_RETURN_IF_ERROR(CheckActor(actor, "a fit"));
  FDM_RETURN_IF_ERROR(CheckText("notes", request.notes));
  // The whole fit is one write transaction, so it sees exactly the measurements it records.
  FDM_ASSIGN_OR_RETURN(Transaction tx,
                       Transaction::Begin(impl_->db, Transaction::Kind::kImmediate));
  FDM_ASSIGN_OR_RETURN(const Profile p, impl_->LoadProfile(profile));
  std::vector<int64_t> run_ids = request.run_ids;
  if (run_ids.empty()) {
    FDM_ASSIGN_OR_RETURN(
        Statement s,
        impl_->Prepare("SELECT id FROM calibration_runs WHERE profile_id = ? ORDER BY id"));
    s.Bind(1, p.id);
    FDM_ASSIGN_OR_RETURN(run_ids,
                         Collect<int64_t>(s, [](const Statement& st) { return st.Int(0); }));
  }
  std::vector<FitPoint> points;
  std::vector<Measurement> measured;
  std::vector<int64_t> used_runs;
  for (int64_t id : run_ids) {
    FDM_ASSIGN_OR_RETURN(const CalibrationRun run, impl_->LoadRun(id));
    if (run.profile != p.name) {
      return Status::InvalidArgument(
          fmt::format("run {} belongs to profile '{}', not '{}'", id, run.profile, p.name));
    }
    FDM_ASSIGN_OR_RETURN(const std::vector<Measurement> ms, impl_->LoadMeasurements(id));
    bool used = false;
    for (const Measurement& m : ms) {
      if (m.withdrawal) continue;
      // Rows written before thicknesses were stored as their block layer (or imported as
      // typed) are grouped by the layer they stand for.
      Result<Length> layer = BlockLayerFor(m.thickness);
      points.push_back({layer ? *layer : m.thickness, m.flow_mm3_per_s, m.width});
      measured.push_back(m);
      used = true;
    }
    if (used) used_runs.push_back(id);
  }
  if (points.empty()) {
    return Status::FailedPrecondition("profile '" + p.name +
                                      "' has no measurements to fit (record some first)");
  }
  FitOptions options;
  options.model = request.model;
  options.segments = request.segments;
  options.head_speed_mm_per_s = p.head_speed_mm_per_s;
  Result<FittedCurves> fitted = FitFlowCurves(points, options);
  if (!fitted) return fitted.error().WithContext("profile '" + p.name + "'");
  std::vector<int64_t> left_out;
  if (request.exclude_flagged) {
    left_out = ComputeResiduals(fitted->curves, measured).flagged_ids;
    if (!left_out.empty()) {
      std::vector<FitPoint> kept;
      for (size_t i = 0; i < measured.size(); ++i) {
        if (std::find(left_out.begin(), left_out.end(), measured[i].id) == left_out.end()) {
          kept.push_back(points[i]);
        }
      }
      fitted = FitFlowCurves(kept, options);
      if (!fitted) {
        return fitted.error().WithContext(fmt::format(
            "profile '{}' without the {} flagged measurements", p.name, left_out.size()));
      }
    }
  }
  FitRecord fit;
  fit.uid = NewUid();
  fit.profile = p.name;
  fit.model = fitted->model;
  fit.origin = FitOrigin::kFit;
  fit.created_at = impl_->Now();
  fit.operator_name = std::string(actor);
  fit.notes = request.notes;
  if (!left_out.empty()) {
    fit.notes += fmt::format(
        "{}left out as outliers (modified z-score above {:g}): "
        "measurements {}",
        fit.notes.empty() ? "" : "; ", kOutlierZ, fmt::join(left_out, ", "));
  }
  fit.rms_mm = fitted->rms_mm;
  fit.points = fitted->points;
  for (size_t i = 0; i < fitted->curves.size(); ++i) {
    fit.curves.push_back({std::move(fitted->curves[i]), fitted->residuals[i]});
  }
  FDM_ASSIGN_OR_RETURN(const int64_t fit_id, impl_->InsertFit(fit, p.id, used_runs));
  JsonWriter d(false);
  d.BeginObject().Member("uid", fit.uid).Member("model", FlowModelKindName(fit.model));
  d.Member("points", fit.points).Member("rms_residual_mm", fitted->rms_mm);
  d.Key("runs").BeginArray();
  for (int64_t r : used_runs) d.Int(r);
  d.EndArray().Key("left_out").BeginArray();
  for (int64_t m : left_out) d.Int(m);
  d.EndArray().EndObject();
  FDM_RETURN_IF_ERROR(impl_->Audit(actor, "store-fit", "flow_fits", fit_id, p.id, d.str()));
  FDM_RETURN_IF_ERROR(tx.Commit());
  FDM_ASSIGN_OR_RETURN(FitRecord stored, impl_->LoadFit(fit_id));
  stored.left_out = std::move(left_out);
  return stored;
}

Result<std::vector<Measurement>> CalibrationDb::FitMeasurements(int64_t fit_id) {
  FDM_ASSIGN_OR_RETURN(Transaction tx, Transaction::Begin(impl_->db, Transaction::Kind::kDeferred));
  FDM_RETURN_IF_ERROR(impl_->LoadFit(fit_id));
  FDM_ASSIGN_OR_RETURN(
      Statement s, impl_->Prepare("SELECT run_id FROM fit_runs WHERE fit_id = ? ORDER BY run_id"));
  s.Bind(1, fit_id);
  FDM_ASSIGN_OR_RETURN(const std::vector<int64_t> runs,
                       Collect<int64_t>(s, [](const Statement& st) { return st.Int(0); }));
  std::vector<Measurement> out;
  for (int64_t run : runs) {
    FDM_ASSIGN_OR_RETURN(std::vector<Measurement> ms, impl_->LoadMeasurements(run));
    for (Measurement& m : ms) {
      if (!m.withdrawal) out.push_back(std::move(m));
    }
  }
  return out;
}

Result<bool> CalibrationDb::Activate(int64_t fit_id, std::string_view actor) {
  FDM_RETURN_IF_ERROR(impl_->RequireWritable());
  FDM_RETURN_IF_ERROR(CheckActor(actor, "an activation"));
  FDM_ASSIGN_OR_RETURN(Transaction tx,
                       Transaction::Begin(impl_->db, Transaction::Kind::kImmediate));
  FDM_ASSIGN_OR_RETURN(const FitRecord fit, impl_->LoadFit(fit_id));
  if (fit.active) return false;
  // Activate only what the slicer can load.
  std::vector<FlowCurve> curves;
  for (const StoredCurve& c : fit.curves) curves.push_back(c.curve);
  Result<std::unique_ptr<StoredFlowModel>> model =
      StoredFlowModel::FromCurves(fit.profile, std::move(curves));
  if (!model) {
    return Status::FailedPrecondition(
        fmt::format("fit {} cannot be activated: the slicer could not load it: {}", fit_id,
                    model.error().message()));
  }
  FDM_ASSIGN_OR_RETURN(const Profile p, impl_->LoadProfile(fit.profile));
  FDM_ASSIGN_OR_RETURN(const std::optional<int64_t> previous, impl_->ActiveFitId(p.id));
  FDM_RETURN_IF_ERROR(impl_->InsertActivation(p.id, fit_id, actor));
  JsonWriter d(false);
  d.BeginObject().Member("fit_uid", fit.uid).Key("previous_fit_id");
  if (previous) {
    d.Int(*previous);
  } else {
    d.Null();
  }
  d.EndObject();
  FDM_RETURN_IF_ERROR(impl_->Audit(actor, "activate", "flow_fits", fit_id, p.id, d.str()));
  FDM_RETURN_IF_ERROR(tx.Commit());
  return true;
}

Result<FitRecord> CalibrationDb::GetFit(int64_t fit_id) {
  FDM_ASSIGN_OR_RETURN(Transaction tx, Transaction::Begin(impl_->db, Transaction::Kind::kDeferred));
  return impl_->LoadFit(fit_id);
}

Result<std::vector<FitRecord>> CalibrationDb::ListFits(std::string_view profile) {
  FDM_ASSIGN_OR_RETURN(Transaction tx, Transaction::Begin(impl_->db, Transaction::Kind::kDeferred));
  FDM_ASSIGN_OR_RETURN(const Profile p, impl_->LoadProfile(profile));
  FDM_ASSIGN_OR_RETURN(Statement s,
                       impl_->Prepare("SELECT id FROM flow_fits WHERE profile_id = ? ORDER BY id"));
  s.Bind(1, p.id);
  FDM_ASSIGN_OR_RETURN(const std::vector<int64_t> ids,
                       Collect<int64_t>(s, [](const Statement& st) { return st.Int(0); }));
  std::vector<FitRecord> out;
  for (int64_t id : ids) {
    FDM_ASSIGN_OR_RETURN(FitRecord fit, impl_->LoadFit(id));
    out.push_back(std::move(fit));
  }
  return out;
}

Result<FitRecord> CalibrationDb::ActiveFit(std::string_view profile) {
  // One read transaction: the activation and the fit it names are read from one snapshot.
  FDM_ASSIGN_OR_RETURN(Transaction tx, Transaction::Begin(impl_->db, Transaction::Kind::kDeferred));
  FDM_ASSIGN_OR_RETURN(const Profile p, impl_->LoadProfile(profile));
  FDM_ASSIGN_OR_RETURN(const std::optional<int64_t> id, impl_->ActiveFitId(p.id));
  if (!id) {
    return Status::NotFound("profile '" + p.name +
                            "' has no active fit (fit its measurements, then activate one)");
  }
  return impl_->LoadFit(*id);
}

Result<std::vector<AuditEntry>> CalibrationDb::History(const HistoryFilter& filter) {
  std::string sql = "SELECT id, at, operator, action, entity, entity_id, details FROM audit_log ";
  std::optional<int64_t> profile_id;
  if (!filter.profile.empty()) {
    FDM_ASSIGN_OR_RETURN(const Profile p, impl_->LoadProfile(filter.profile));
    profile_id = p.id;
    sql += "WHERE profile_id = ? ";
  }
  sql += "ORDER BY id DESC LIMIT ?";
  FDM_ASSIGN_OR_RETURN(Statement s, impl_->Prepare(sql));
  int i = 1;
  if (profile_id) s.Bind(i++, *profile_id);
  s.Bind(i, filter.limit > 0 ? filter.limit : -1);
  return Collect<AuditEntry>(s, [](const Statement& st) {
    return AuditEntry{st.Int(0),  st.Text(1),        st.Text(2), st.Text(3),
                      st.Text(4), st.OptionalInt(5), st.Text(6)};
  });
}

}  // namespace fdm::calibdb
