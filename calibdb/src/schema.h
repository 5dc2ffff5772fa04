// The database schema and its forward migrations. PRAGMA user_version holds the version: 0 is an
// empty file, migrations run inside the opener's one transaction, and a database newer
// than this program is refused rather than guessed at.
//
// Thread-safety: functions over one Connection, which the caller owns.
#pragma once

#include <string>
#include <string_view>

#include "fdm/common/result.h"
#include "fdm/sqlite/sqlite.h"

namespace fdm::calibdb {

// The schema this program writes. See calibdb/README.md for what each version added.
inline constexpr int kCurrentSchemaVersion = 4;
// PRAGMA application_id of a calibration database ("FDMC").
inline constexpr int kApplicationId = 0x46444d43;

// Refuses what is not a calibration database, by reading only: "not an fdmd calibration
// database: ..." as a DataError, `what` saying what the file is.
Status NotACalibrationDatabase(std::string_view what);

// The schema version of `db`: 0 for an SQLite file with no tables and no application id. Reads
// only. DataError (NotACalibrationDatabase) for another program's database: an application id
// other than ours, or tables or a version without our application id.
Result<int> ReadSchemaVersion(sql::Connection& db);

// Migrates `db` from schema `from` to `target` (from <= target <= kCurrentSchemaVersion) inside
// the caller's IMMEDIATE transaction, so a process killed halfway leaves the file as it was.
// The caller switches foreign keys off first (a table rebuild needs that; PRAGMA foreign_keys
// cannot change inside a transaction); each step runs a foreign key check. Once the audit log
// exists (version 3) the migration is recorded there as `actor` at `now` ("create-database"
// for a new file, else "migrate").
Status Migrate(sql::Connection& db, int from, int target, std::string_view now,
               std::string_view actor);

// The SQL of the migration from `from` to from + 1. REQUIRES: 0 <= from < kCurrentSchemaVersion.
std::string_view MigrationSql(int from);

}  // namespace fdm::calibdb
