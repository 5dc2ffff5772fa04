// The database schema and its forward migrations. PRAGMA user_version holds the version: 0 is an
// empty file, each migration moves it up by one inside its own transaction, and a database newer
// than this program is refused rather than guessed at.
//
// Thread-safety: functions over one Connection, which the caller owns.
#pragma once

#include <string>
#include <string_view>

#include "fdm/common/status.h"
#include "sqlite.h"

namespace fdm::calibdb {

// The schema this program writes. See calibdb/README.md for what each version added.
inline constexpr int kCurrentSchemaVersion = 3;
// PRAGMA application_id of a calibration database ("FDMC").
inline constexpr int kApplicationId = 0x46444d43;

// Migrates `db` up to `target` (<= kCurrentSchemaVersion). Each step runs in one IMMEDIATE
// transaction with foreign keys off (a table rebuild needs that), checks foreign keys before it
// commits; once the audit log exists (version 3) the last step records the migration there as
// `actor` at `now` ("create-database" for a new file).
// FailedPrecondition when the database is newer than this program; DataError when the file is
// an SQLite database of something else.
Status Migrate(sql::Connection& db, int target, std::string_view now, std::string_view actor);

// The SQL of the migration from `from` to from + 1. REQUIRES: 0 <= from < kCurrentSchemaVersion.
std::string_view MigrationSql(int from);

}  // namespace fdm::calibdb
