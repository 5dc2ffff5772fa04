// The job store's schema and its forward migrations. PRAGMA user_version holds the version (0:
// an empty file), PRAGMA application_id marks the file as a job store, migrations run inside the
// opener's one IMMEDIATE transaction, and a file newer than this program is refused.
//
// Thread-safety: functions over one Connection, which the caller owns.
#pragma once

#include <string_view>

#include "fdm/common/result.h"
#include "fdm/sqlite/sqlite.h"

namespace fdm::jobstore {

// PRAGMA application_id of a job store ("FDMJ").
inline constexpr int kJobStoreApplicationId = 0x46444d4a;

// The version of `db`: 0 for an SQLite file with no tables and no application id. DataError for
// another program's database, FailedPrecondition for a newer schema than this program knows.
Result<int> ReadJobStoreVersion(sql::Connection& db, std::string_view path);

// Migrates `db` from `from` to the current version inside the caller's transaction.
Status MigrateJobStore(sql::Connection& db, int from);

}  // namespace fdm::jobstore
