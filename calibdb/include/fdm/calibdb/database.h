// CalibrationDb: the calibration database, one SQLite file. It records machines, materials,
// nozzles, profiles, calibration runs and their measurements, fits flow curves from them, and
// keeps every fit and every activation (a profile uses the fit activated last; older fits stay
// for history). Every change is one transaction that also appends to the audit log, so a change
// is either wholly in the file or not at all, even if the process dies halfway. Measurements are
// never changed or deleted: a wrong one is withdrawn (with who, when and why) and fits leave it
// out.
//
// Opening looks at the file before anything writes to it (database_file.h): another program's
// SQLite database, or a file that is not SQLite, is refused unchanged, and only OpenMode::kCreate
// turns a missing or empty file into a calibration database. A writer keeps the file in WAL mode
// with foreign keys on and a busy timeout: readers never block a writer or each other, and
// writers in other processes are waited for (up to the timeout) instead of failing. A reader
// (OpenMode::kReadOnly) writes nothing and never creates a -wal or -shm file that the owner of
// the database could not write, so it works in a folder it cannot write and beside another
// user's writer.
//
// Values are validated before anything is written; a refused change writes nothing. Failures
// are Status: InvalidArgument for an argument outside its range (the message names the value
// and the range or physical floor), NotFound for an unknown profile, run, fit or measurement or
// a missing database, DataError for a file or an import document that is not what it must be
// (another program's database, a conflict with what is stored, a value below a floor in a
// file), FailedPrecondition for a schema newer than this program (or older, when read only),
// Unavailable when the database stayed busy past the timeout.
//
// Thread-safety: one CalibrationDb is one connection and must be used by one thread at a time.
// Open one per thread or process; any number may share the file.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "fdm/calibdb/exchange.h"
#include "fdm/calibdb/fitting.h"
#include "fdm/calibdb/records.h"
#include "fdm/common/result.h"

namespace fdm::calibdb {

enum class OpenMode {
  // Reads only: no write, no pragma that changes the file, no -wal or -shm file created that the
  // owner could not use. The schema must be current (FailedPrecondition otherwise, naming the
  // command that migrates it); a missing or empty file is NotFound.
  kReadOnly,
  // Reads and writes a calibration database, migrating an older schema first; a missing or
  // empty file is NotFound.
  kReadWrite,
  // kReadWrite, and a missing or empty file (0 bytes, or SQLite with no tables and no
  // application id) becomes a calibration database: the schema and, with seed_defaults, the
  // defaults in one transaction. A database whose defaults are missing gets them.
  kCreate,
};

struct OpenOptions {
  OpenMode mode = OpenMode::kCreate;
  // A created database gets the defaults (defaults.h).
  bool seed_defaults = true;
  // How long to wait for another process's write lock before giving up with Unavailable.
  std::chrono::milliseconds busy_timeout{5000};
  // Migrate only this far. Tests use it to build old schemas; everything else keeps the default.
  int schema_version = -1;  // -1: the current version
  // Who is recorded for the migrations and defaults this Open may write.
  std::string actor = "fdm-calibdb";
  // The clock for the times recorded; the system clock unless a test injects one.
  std::function<std::chrono::system_clock::time_point()> clock;
};

// Which measurements a fit uses, and how.
struct FitRequest {
  FlowModelKind model = FlowModelKind::kContinuous;
  int segments = 1;              // piecewise_log only
  std::vector<int64_t> run_ids;  // empty: every run of the profile
  std::string notes;
  // Fit once, flag outliers (residuals.h), and fit again without them; the fit's notes and
  // audit entry name the measurements left out.
  bool exclude_flagged = false;
};

struct HistoryFilter {
  std::string profile;  // empty: every profile
  int limit = 50;       // newest first
};

class CalibrationDb {
 public:
  // Opens the database at `path` as `options.mode` says, migrating it to the current schema
  // unless read only. DataError (the file left unchanged) when the file is not a calibration
  // database, NotFound when it is missing, empty or a directory, FailedPrecondition when its
  // schema is newer than this program.
  static Result<CalibrationDb> Open(const std::string& path, const OpenOptions& options = {});

  CalibrationDb(CalibrationDb&&) noexcept;
  CalibrationDb& operator=(CalibrationDb&&) noexcept;
  ~CalibrationDb();

  const std::string& path() const;
  // The schema version of the file as opened (after migration).
  int schema_version() const;

  // Reference data. Each returns the new row's id; a duplicate name is InvalidArgument.
  // Listed by name.
  Result<int64_t> AddMachine(const Machine& machine, std::string_view actor);
  Result<int64_t> AddMaterial(const Material& material, std::string_view actor);
  Result<int64_t> AddNozzle(const Nozzle& nozzle, std::string_view actor);
  Result<std::vector<Machine>> ListMachines();
  Result<std::vector<Material>> ListMaterials();
  Result<std::vector<Nozzle>> ListNozzles();

  // A new profile. NotFound for an unknown machine, material or nozzle; InvalidArgument when a
  // temperature is outside the machine's range or the head speed is not positive.
  Result<Profile> AddProfile(const ProfileSpec& spec, std::string_view actor);
  Result<std::vector<Profile>> ListProfiles();
  Result<Profile> GetProfile(std::string_view name);

  // Records a calibration run of `profile` with `flow` (the parameter set is the profile's
  // temperatures and style with that flow setting) when it is created.
  Result<CalibrationRun> CreateRun(std::string_view profile, FlowSetting flow,
                                   std::string_view actor, std::string_view notes);
  Result<CalibrationRun> GetRun(int64_t run_id);
  Result<std::vector<CalibrationRun>> ListRuns(std::string_view profile);

  // Adds measurements to a run, all or none. Each layer thickness must be one of the calibration
  // block's and inside the nozzle's layer range; flow and width positive and finite; z inside
  // the block. `measured_at` and `operator_name` left empty are filled with now and `actor`.
  // Returns the new ids in order.
  Result<std::vector<int64_t>> AddMeasurements(int64_t run_id,
                                               const std::vector<Measurement>& measurements,
                                               std::string_view actor);
  // The same, naming a refused measurement i by `describe(i)` (e.g. "sheet.csv: line 7").
  Result<std::vector<int64_t>> AddMeasurements(int64_t run_id,
                                               const std::vector<Measurement>& measurements,
                                               std::string_view actor,
                                               const std::function<std::string(size_t)>& describe);
  // The run's measurements, withdrawn ones included (with their Withdrawal).
  Result<std::vector<Measurement>> ListMeasurements(int64_t run_id);
  // Withdraws a measurement: it stays, with who withdrew it, when and why, and fits leave it out
  // from now on. Returns false, and writes nothing, when it already is withdrawn. NotFound for
  // an unknown measurement; InvalidArgument for an empty or too long reason.
  Result<bool> WithdrawMeasurement(int64_t measurement_id, std::string_view reason,
                                   std::string_view actor);

  // Fits curves to the measurements (not withdrawn) of the requested runs of `profile` and
  // stores them as a new fit, not active. Returns the stored fit with its residuals, and in
  // `left_out` the flagged measurements it left out when request.exclude_flagged.
  Result<FitRecord> Fit(std::string_view profile, const FitRequest& request,
                        std::string_view actor);
  // The measurements of the runs `fit_id` came from that are not withdrawn now, oldest first:
  // what its residuals and steps are shown against. Empty for defaults and imported tables.
  Result<std::vector<Measurement>> FitMeasurements(int64_t fit_id);
  // Makes `fit_id` the fit its profile uses from now on; earlier fits stay. Returns false, and
  // writes nothing, when it already is the active fit. FailedPrecondition, writing nothing, when
  // the slicer could not load the fit as a model (StoredFlowModel::FromCurves refuses it).
  Result<bool> Activate(int64_t fit_id, std::string_view actor);
  Result<FitRecord> GetFit(int64_t fit_id);
  // The profile's fits, oldest first, with `active` set on the one in use.
  Result<std::vector<FitRecord>> ListFits(std::string_view profile);
  // The fit in use. NotFound when the profile has none activated.
  Result<FitRecord> ActiveFit(std::string_view profile);

  // The audit log, newest first.
  Result<std::vector<AuditEntry>> History(const HistoryFilter& filter);

  // Everything recorded for one profile, for export.
  Result<ExchangeDocument> Export(std::string_view profile);
  // Adds what `document` holds, in one transaction. Machine, material, nozzle and profile are
  // matched by name (and must agree with what is stored), runs and fits by uid (those already
  // present are skipped, so importing a file twice changes nothing); a present run gets the
  // measurements the file holds beyond the stored ones (those both hold must agree), and
  // withdrawals are added to the measurements they name. Imported fits are not activated.
  // DataError when the document contradicts the database or holds a value out of range.
  Result<ImportSummary> Import(const ExchangeDocument& document, std::string_view actor);

  // The connection and its row-level operations; defined and used only inside the library.
  struct Impl;

 private:
  explicit CalibrationDb(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace fdm::calibdb
