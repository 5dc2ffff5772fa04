// CalibrationDb's connection and the row-level operations its public calls are made of: loading
// and inserting reference data, runs, measurements, fits and activations, and the audit log. Each
// runs inside the caller's transaction; none validates beyond what its comment says.
//
// Thread-safety: as CalibrationDb (one thread at a time).
#pragma once

#include <chrono>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "fdm/calibdb/database.h"
#include "fdm/common/json_writer.h"
#include "fdm/sqlite/sqlite.h"
#include "rows.h"

namespace fdm::calibdb {

// The three kinds of reference data, for the code that treats them alike.
struct ReferenceTable {
  std::string_view table;   // "machines"
  std::string_view noun;    // "machine"
  std::string_view action;  // "create-machine"
};
inline constexpr ReferenceTable kMachines{"machines", "machine", "create-machine"};
inline constexpr ReferenceTable kMaterials{"materials", "material", "create-material"};
inline constexpr ReferenceTable kNozzles{"nozzles", "nozzle", "create-nozzle"};

struct CalibrationDb::Impl {
  sql::Connection db;
  std::string path;
  int version = 0;
  bool read_only = false;
  std::function<std::chrono::system_clock::time_point()> clock;

  std::string Now() const;
  Result<sql::Statement> Prepare(std::string_view sql) { return db.Prepare(sql); }
  // FailedPrecondition when the database was opened read only.
  Status RequireWritable() const;

  // Appends to the audit log; `details` is one JSON object.
  Status Audit(std::string_view actor, std::string_view action, std::string_view entity,
               std::optional<int64_t> entity_id, std::optional<int64_t> profile_id,
               std::string_view details);
  // {"name": name}, the details of a new reference row.
  static std::string NameDetails(std::string_view name);

  Result<std::optional<int64_t>> FindId(std::string_view table, std::string_view name);
  Result<Profile> LoadProfile(std::string_view name);
  std::string UnknownProfileMessage(std::string_view name);
  Result<Machine> LoadMachine(std::string_view name);
  Result<Nozzle> LoadNozzle(std::string_view name);
  Result<Material> LoadMaterial(std::string_view name);
  Result<CalibrationRun> LoadRun(int64_t id);
  Result<std::vector<Measurement>> LoadMeasurements(int64_t run_id);

  Result<int64_t> InsertMachine(const Machine& m);
  Result<int64_t> InsertMaterial(const Material& m);
  Result<int64_t> InsertNozzle(const Nozzle& n);
  // Checks the profile against its machine and inserts it with its audit entry.
  Result<int64_t> InsertProfile(const ProfileSpec& spec, std::string_view actor);
  Result<int64_t> InsertRun(const CalibrationRun& r, int64_t profile_id);
  // Inserts measurements (already checked) of run `run_id`, filling empty time and operator.
  Result<std::vector<int64_t>> InsertMeasurements(int64_t run_id,
                                                  const std::vector<Measurement>& ms,
                                                  std::string_view actor);
  Status InsertWithdrawal(int64_t measurement_id, const Withdrawal& w);
  // Inserts a fit with its curves, knots and runs.
  Result<int64_t> InsertFit(const FitRecord& fit, int64_t profile_id,
                            const std::vector<int64_t>& run_ids);
  Status InsertActivation(int64_t profile_id, int64_t fit_id, std::string_view actor);
  Result<std::optional<int64_t>> ActiveFitId(int64_t profile_id);
  // Reads a fit's curves and rebuilds (and so re-validates) each FlowCurve.
  Result<std::vector<StoredCurve>> LoadCurves(int64_t fit_id, double head_speed);
  Result<FitRecord> LoadFit(int64_t fit_id);

  // The row of `kind` named `name` through `select` (a SELECT list of rows.h) and `read`, or
  // NotFound "no machine named 'x'".
  template <typename T, typename F>
  Result<T> LoadByName(std::string_view select, F read, const ReferenceTable& kind,
                       std::string_view name) {
    FDM_ASSIGN_OR_RETURN(sql::Statement s, Prepare(std::string(select) + "WHERE name = ?"));
    s.Bind(1, name);
    return One<T>(s, read, "no " + std::string(kind.noun) + " named '" + std::string(name) + "'");
  }

  // Adds a machine, material or nozzle by name after `check`, with its audit entry, in its own
  // transaction. InvalidArgument for a duplicate name.
  template <typename T>
  Result<int64_t> AddReference(const ReferenceTable& kind, const T& row, Status check,
                               Result<int64_t> (Impl::*insert)(const T&), std::string_view actor);
  // Import of one machine, material or nozzle: the stored row of that name must not differ
  // (`differs` names the first difference, empty when none); a missing one is inserted and
  // `added` set. DataError for a difference.
  template <typename T>
  Status ImportReferenceRow(const ReferenceTable& kind, const T& row,
                            Result<T> (Impl::*load)(std::string_view),
                            Result<int64_t> (Impl::*insert)(const T&),
                            std::string (*differs)(const T&, const T&), bool& added);

  // Migrates to `target` and, with `seed`, adds missing defaults, all in one transaction; sets
  // `version`. REQUIRES: foreign keys off (a migration may rebuild a table).
  Status MigrateAndSeed(int target, bool seed, std::string_view actor);
  // The defaults (defaults.h), when the database has no machine yet.
  Status SeedDefaultsIfMissing(std::string_view actor);
};

template <typename T>
Result<int64_t> CalibrationDb::Impl::AddReference(const ReferenceTable& kind, const T& row,
                                                  Status check,
                                                  Result<int64_t> (Impl::*insert)(const T&),
                                                  std::string_view actor) {
  FDM_RETURN_IF_ERROR(RequireWritable());
  FDM_RETURN_IF_ERROR(check);
  FDM_ASSIGN_OR_RETURN(sql::Transaction tx,
                       sql::Transaction::Begin(db, sql::Transaction::Kind::kImmediate));
  FDM_ASSIGN_OR_RETURN(const std::optional<int64_t> existing, FindId(kind.table, row.name));
  if (existing) {
    return Status::InvalidArgument("a " + std::string(kind.noun) + " named '" + row.name +
                                   "' exists");
  }
  FDM_ASSIGN_OR_RETURN(const int64_t id, (this->*insert)(row));
  FDM_RETURN_IF_ERROR(
      Audit(actor, kind.action, kind.table, id, std::nullopt, NameDetails(row.name)));
  FDM_RETURN_IF_ERROR(tx.Commit());
  return id;
}

template <typename T>
Status CalibrationDb::Impl::ImportReferenceRow(const ReferenceTable& kind, const T& row,
                                               Result<T> (Impl::*load)(std::string_view),
                                               Result<int64_t> (Impl::*insert)(const T&),
                                               std::string (*differs)(const T&, const T&),
                                               bool& added) {
  Result<T> stored = (this->*load)(row.name);
  if (stored) {
    if (std::string d = differs(row, *stored); !d.empty()) {
      return Status::DataError(std::string(kind.noun) + " '" + row.name +
                               "' in the file differs from the database's (" + d + ")");
    }
    return Status::Ok();
  }
  if (stored.error().code() != StatusCode::kNotFound) return stored.error();
  FDM_RETURN_IF_ERROR((this->*insert)(row));
  added = true;
  return Status::Ok();
}

}  // namespace fdm::calibdb
