// CalibrationDb: the calibration database, one SQLite file. It records machines, materials,
// nozzles, profiles, calibration runs and their measurements, fits flow curves from them, and
// keeps every fit and every activation (a profile uses the fit activated last; older fits stay
// for history). Every change is one transaction that also appends to the audit log, so a change
// is either wholly in the file or not at all, even if the process dies halfway.
//
// The file is opened in WAL mode with foreign keys on and a busy timeout: readers never block a
// writer or each other, and writers in other processes are waited for (up to the timeout)
// instead of failing. Values are validated before anything is written; a refused change writes
// nothing. Failures are Status: NotFound for an unknown profile, run or fit, InvalidArgument for
// a value outside its range (the message names the value and the range), Unavailable when the
// database stayed busy past the timeout.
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

struct OpenOptions {
  // Create the file when it does not exist; otherwise a missing file is NotFound.
  bool create = true;
  // A newly created database gets the defaults (defaults.h).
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
};

struct HistoryFilter {
  std::string profile;  // empty: every profile
  int limit = 50;       // newest first
};

class CalibrationDb {
 public:
  // Opens (and by default creates) the database at `path`, migrating it to the current schema.
  // DataError when the file is not a calibration database, FailedPrecondition when its schema is
  // newer than this program.
  static Result<CalibrationDb> Open(const std::string& path, const OpenOptions& options = {});

  CalibrationDb(CalibrationDb&&) noexcept;
  CalibrationDb& operator=(CalibrationDb&&) noexcept;
  ~CalibrationDb();

  const std::string& path() const;
  // The schema version of the file as opened (after migration).
  int schema_version() const;

  // Reference data. Each returns the new row's id; a duplicate name is InvalidArgument.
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
  Result<std::vector<Measurement>> ListMeasurements(int64_t run_id);

  // Fits curves to the measurements of the requested runs of `profile` and stores them as a new
  // fit, not active. Returns the stored fit with its residuals.
  Result<FitRecord> Fit(std::string_view profile, const FitRequest& request,
                        std::string_view actor);
  // Makes `fit_id` the fit its profile uses from now on; earlier fits stay. Returns false, and
  // writes nothing, when it already is the active fit.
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
  // present are skipped, so importing a file twice changes nothing). Imported fits are not
  // activated.
  Result<ImportSummary> Import(const ExchangeDocument& document, std::string_view actor);

 private:
  struct Impl;
  explicit CalibrationDb(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace fdm::calibdb
