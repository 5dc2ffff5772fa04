#include "schema.h"

#include <string>

#include <fmt/format.h>

#include "fdm/jobstore/job_store.h"

namespace fdm::jobstore {
namespace {

// Version 1: jobs with their parts, events and per-z-step checkpoints; stored parts; plates.
constexpr std::string_view kSchema1 = R"sql(
PRAGMA application_id = 1178881354;
CREATE TABLE parts (
  hash TEXT PRIMARY KEY CHECK (length(hash) = 16 AND hash NOT GLOB '*[^0-9a-f]*'),
  size_bytes INTEGER NOT NULL CHECK (size_bytes > 0),
  stored_unix_ms INTEGER NOT NULL
) WITHOUT ROWID;
CREATE TABLE jobs (
  id INTEGER PRIMARY KEY,
  name TEXT NOT NULL CHECK (length(name) BETWEEN 1 AND 255),
  state TEXT NOT NULL CHECK (state IN ('queued', 'slicing', 'ready', 'printing', 'paused', 'done',
                                       'failed', 'cancelled', 'interrupted')),
  method TEXT NOT NULL CHECK (method IN ('local', 'conventional', 'uniform')),
  profile TEXT NOT NULL CHECK (length(profile) BETWEEN 1 AND 64),
  machine TEXT NOT NULL CHECK (length(machine) BETWEEN 1 AND 64),
  priority INTEGER NOT NULL CHECK (priority BETWEEN -1000 AND 1000),
  not_before_unix_ms INTEGER,
  created_unix_ms INTEGER NOT NULL,
  updated_unix_ms INTEGER NOT NULL,
  checkpoint_command_index INTEGER CHECK (checkpoint_command_index >= 0),
  checkpoint_z_step INTEGER CHECK (checkpoint_z_step >= 0),
  checkpoint_unix_ms INTEGER,
  CHECK ((checkpoint_command_index IS NULL) = (checkpoint_z_step IS NULL))
);
CREATE INDEX jobs_machine_state ON jobs(machine, state, priority DESC, id);
CREATE TABLE job_parts (
  job_id INTEGER NOT NULL REFERENCES jobs(id) ON DELETE CASCADE,
  idx INTEGER NOT NULL CHECK (idx >= 0),
  name TEXT NOT NULL CHECK (length(name) BETWEEN 1 AND 255),
  part_hash TEXT NOT NULL REFERENCES parts(hash),
  corner_x_mm REAL,
  corner_y_mm REAL,
  corner_z_mm REAL,
  CHECK ((corner_x_mm IS NULL) = (corner_y_mm IS NULL) AND
         (corner_y_mm IS NULL) = (corner_z_mm IS NULL)),
  PRIMARY KEY (job_id, idx)
) WITHOUT ROWID;
CREATE INDEX job_parts_hash ON job_parts(part_hash);
CREATE TABLE job_events (
  id INTEGER PRIMARY KEY,
  job_id INTEGER NOT NULL REFERENCES jobs(id) ON DELETE CASCADE,
  at_unix_ms INTEGER NOT NULL,
  from_state TEXT,
  to_state TEXT NOT NULL,
  reason TEXT NOT NULL,
  actor TEXT NOT NULL CHECK (length(actor) > 0)
);
CREATE INDEX job_events_job ON job_events(job_id, id);
CREATE TABLE checkpoints (
  job_id INTEGER NOT NULL REFERENCES jobs(id) ON DELETE CASCADE,
  z_step INTEGER NOT NULL CHECK (z_step >= 0),
  command_index INTEGER NOT NULL CHECK (command_index >= 0),
  at_unix_ms INTEGER NOT NULL,
  PRIMARY KEY (job_id, z_step)
) WITHOUT ROWID;
CREATE TABLE plates (
  machine TEXT PRIMARY KEY CHECK (length(machine) BETWEEN 1 AND 64),
  clear INTEGER NOT NULL CHECK (clear IN (0, 1)),
  changed_unix_ms INTEGER NOT NULL,
  actor TEXT NOT NULL CHECK (length(actor) > 0)
) WITHOUT ROWID;
)sql";

constexpr std::string_view kMigrations[] = {kSchema1};
static_assert(std::size(kMigrations) == kJobStoreSchemaVersion);

}  // namespace

Result<int> ReadJobStoreVersion(sql::Connection& db, std::string_view path) {
  FDM_ASSIGN_OR_RETURN(const int64_t app, db.QueryInt("PRAGMA application_id"));
  FDM_ASSIGN_OR_RETURN(const int64_t version, db.QueryInt("PRAGMA user_version"));
  FDM_ASSIGN_OR_RETURN(const int64_t tables,
                       db.QueryInt("SELECT count(*) FROM sqlite_schema WHERE type = 'table'"));
  if (app == 0 && version == 0 && tables == 0) return 0;
  if (app != kJobStoreApplicationId) {
    return Status::DataError(fmt::format(
        "{}: not an fdmd job store (another program's SQLite database: application id {:#x}, "
        "{} tables); move it away or give fdmd another state directory",
        path, app, tables));
  }
  if (version > kJobStoreSchemaVersion) {
    return Status::FailedPrecondition(
        fmt::format("{}: the job store has schema version {}, newer than this fdmd knows ({}); "
                    "run the fdmd that wrote it",
                    path, version, kJobStoreSchemaVersion));
  }
  return static_cast<int>(version);
}

Status MigrateJobStore(sql::Connection& db, int from) {
  for (int v = from; v < kJobStoreSchemaVersion; ++v) {
    FDM_RETURN_IF_ERROR(
        db.Exec(kMigrations[v])
            .WithContext(fmt::format("migrating the job store from schema {} to {}", v, v + 1)));
    FDM_RETURN_IF_ERROR(db.Exec(fmt::format("PRAGMA user_version = {}", v + 1)));
  }
  return Status::Ok();
}

}  // namespace fdm::jobstore
