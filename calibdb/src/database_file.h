// What lies at a database path, found before anything opens it for writing: nothing, an empty
// file (or an SQLite file with no tables and no application id), or a calibration database.
// Looking changes nothing: the header is read with plain read(2), and the one SQLite connection
// it may need (to count an unknown file's tables) is opened read-only and `immutable`, so it
// takes no lock and creates no -wal, -shm or journal file.
//
// Thread-safety: pure function over the file system.
#pragma once

#include <cstdint>
#include <string>

#include "fdm/common/result.h"

namespace fdm::calibdb {

struct DatabaseFile {
  enum class Kind {
    kMissing,      // no file at the path
    kEmpty,        // 0 bytes, or an SQLite database with no tables, application id 0, version 0
    kCalibration,  // an fdmd calibration database (or an SQLite file whose WAL decides: the
                   // connection checks again before it writes)
  };
  Kind kind = Kind::kMissing;
  int64_t user_version = 0;  // as the file's header says (the WAL may hold a newer one)
  bool wal_mode = false;     // the header says the file is in WAL mode
  bool wal_files = false;    // its -wal and -shm files both exist
  // A reader may let SQLite create the -wal and -shm files: this process owns the database file
  // and may write its folder, so whatever it creates, the owner can use.
  bool reader_may_create_wal_files = false;
};

// Inspects `path`. NotFound for a directory or a file that cannot be read; DataError naming the
// file and what it is for a file that is not SQLite, another program's SQLite database (its
// application id, user version and first tables) or an SQLite file with tables but no
// application id.
Result<DatabaseFile> InspectDatabaseFile(const std::string& path);

// `path` as an SQLite "file:" URI with the query `query` ("immutable=1"), '%', '?' and '#'
// escaped.
std::string SqliteFileUri(const std::string& path, const std::string& query);

}  // namespace fdm::calibdb
