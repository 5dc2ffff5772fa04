// Opening looks before it writes: another program's database is refused unchanged, only the
// create mode turns a missing or empty file into a calibration database, and a reader writes
// nothing at all.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <fstream>
#include <iterator>

#include "fdm/calibdb/database.h"
#include "fdm/calibdb/defaults.h"
#include "fdm/common/atomic_file.h"
#include "test_util.h"

namespace fdm::calibdb {
namespace {

using testing::RawDb;
using testing::TempDir;

std::string Bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

bool Exists(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0;
}

OpenOptions Mode(OpenMode mode) {
  OpenOptions o;
  o.mode = mode;
  return o;
}

constexpr OpenMode kAllModes[] = {OpenMode::kReadOnly, OpenMode::kReadWrite, OpenMode::kCreate};

// An SQLite file in rollback-journal mode, written by "another program".
void MakeForeign(const std::string& path, const std::string& sql) {
  RawDb raw(path, /*create=*/true);
  ASSERT_EQ(raw.Exec(sql), "");
}

TEST(Open, AnotherProgramsDatabaseIsRefusedBeforeAnythingChangesIt) {
  TempDir dir;
  const std::string path = dir.File("o.db");
  MakeForeign(path, "CREATE TABLE users (id)");
  const std::string before = Bytes(path);
  ASSERT_EQ(before[18], 1) << "the other program's file starts in rollback-journal mode";
  for (OpenMode mode : kAllModes) {
    Result<CalibrationDb> db = CalibrationDb::Open(path, Mode(mode));
    ASSERT_FALSE(db);
    EXPECT_EQ(db.error().code(), StatusCode::kDataError);
    const std::string& m = db.error().message();
    EXPECT_EQ(m.rfind(path + ": not an fdmd calibration database", 0), 0u) << m;
    EXPECT_NE(m.find("another program's SQLite database"), std::string::npos) << m;
    EXPECT_NE(m.find("1 table: users"), std::string::npos) << m;
    EXPECT_EQ(Bytes(path), before) << "the file changed";
    EXPECT_FALSE(Exists(path + "-wal"));
    EXPECT_FALSE(Exists(path + "-shm"));
  }
  EXPECT_EQ(RawDb(path).Text("PRAGMA journal_mode"), "delete");
}

TEST(Open, AnEmptyDatabaseOfAnotherApplicationIsRefusedUnchanged) {
  TempDir dir;
  const std::string path = dir.File("other.db");
  MakeForeign(path, "PRAGMA application_id = 1234; CREATE TABLE t (x); DROP TABLE t");
  const std::string before = Bytes(path);
  for (OpenMode mode : kAllModes) {
    Result<CalibrationDb> db = CalibrationDb::Open(path, Mode(mode));
    ASSERT_FALSE(db);
    EXPECT_EQ(db.error().code(), StatusCode::kDataError);
    EXPECT_NE(db.error().message().find("application id 0x000004d2"), std::string::npos)
        << db.error().message();
    EXPECT_EQ(Bytes(path), before);
  }
}

TEST(Open, OnlyTheCreateModeTurnsAnEmptyFileIntoADatabase) {
  TempDir dir;
  const std::string zero = dir.File("zero.sqlite");
  ASSERT_TRUE(WriteFileAtomically(zero, "").ok());
  const std::string blank = dir.File("blank.sqlite");
  MakeForeign(blank, "CREATE TABLE t (x); DROP TABLE t");  // an SQLite file with no tables
  for (const std::string& path : {zero, blank}) {
    const std::string before = Bytes(path);
    for (OpenMode mode : {OpenMode::kReadOnly, OpenMode::kReadWrite}) {
      Result<CalibrationDb> db = CalibrationDb::Open(path, Mode(mode));
      ASSERT_FALSE(db) << path;
      EXPECT_EQ(db.error().code(), StatusCode::kNotFound);
      EXPECT_NE(db.error().message().find("an empty file, not a calibration database yet"),
                std::string::npos)
          << db.error().message();
      EXPECT_EQ(Bytes(path), before) << path;
      EXPECT_FALSE(Exists(path + "-wal")) << path;
    }
    Result<CalibrationDb> created = CalibrationDb::Open(path, Mode(OpenMode::kCreate));
    ASSERT_TRUE(created) << created.error().message();
    EXPECT_TRUE(created->GetProfile(kDefaultProfileName)) << path;
  }
}

TEST(Open, AMissingFileIsCreatedOnlyInCreateMode) {
  TempDir dir;
  const std::string path = dir.File("none.sqlite");
  for (OpenMode mode : {OpenMode::kReadOnly, OpenMode::kReadWrite}) {
    Result<CalibrationDb> db = CalibrationDb::Open(path, Mode(mode));
    ASSERT_FALSE(db);
    EXPECT_EQ(db.error().code(), StatusCode::kNotFound);
    EXPECT_FALSE(Exists(path));
  }
  const std::string fifo = dir.File("fifo");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  Result<CalibrationDb> fifo_db = CalibrationDb::Open(fifo, Mode(OpenMode::kReadOnly));
  ASSERT_FALSE(fifo_db) << "a FIFO is not a database, and opening it must not block";
  EXPECT_EQ(fifo_db.error().code(), StatusCode::kNotFound);
  Result<CalibrationDb> dir_db = CalibrationDb::Open(dir.path(), Mode(OpenMode::kCreate));
  ASSERT_FALSE(dir_db);
  EXPECT_EQ(dir_db.error().code(), StatusCode::kNotFound);
  EXPECT_NE(dir_db.error().message().find("is a directory"), std::string::npos);
}

TEST(Open, AReaderWritesNothing) {
  TempDir dir;
  const std::string path = dir.File("c.sqlite");
  ASSERT_TRUE(CalibrationDb::Open(path));
  const std::string before = Bytes(path);
  Result<CalibrationDb> db = CalibrationDb::Open(path, Mode(OpenMode::kReadOnly));
  ASSERT_TRUE(db) << db.error().message();
  EXPECT_TRUE(db->ActiveFit(kDefaultProfileName));
  EXPECT_TRUE(db->History({}));
  EXPECT_TRUE(db->Export(kDefaultProfileName));
  Result<CalibrationRun> run =
      db->CreateRun(kDefaultProfileName, FlowSetting::kDefault, "alice", "");
  ASSERT_FALSE(run);
  EXPECT_EQ(run.error().code(), StatusCode::kFailedPrecondition);
  db = Status::Internal("closed");
  EXPECT_EQ(Bytes(path), before);
}

TEST(Open, AReaderOfAnOlderSchemaAsksForAMigrationAndChangesNothing) {
  TempDir dir;
  const std::string path = dir.File("old.sqlite");
  OpenOptions v3;
  v3.schema_version = 3;
  ASSERT_TRUE(CalibrationDb::Open(path, v3));
  const std::string before = Bytes(path);
  Result<CalibrationDb> db = CalibrationDb::Open(path, Mode(OpenMode::kReadOnly));
  ASSERT_FALSE(db);
  EXPECT_EQ(db.error().code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(db.error().message().find("fdmctl calib init"), std::string::npos);
  EXPECT_EQ(Bytes(path), before);
  Result<CalibrationDb> migrated = CalibrationDb::Open(path, Mode(OpenMode::kReadWrite));
  ASSERT_TRUE(migrated) << migrated.error().message();
  EXPECT_EQ(migrated->schema_version(), 4);
}

TEST(Open, InitFinishesADatabaseWhoseDefaultsAreMissing) {
  TempDir dir;
  const std::string path = dir.File("c.sqlite");
  OpenOptions no_defaults;
  no_defaults.seed_defaults = false;
  ASSERT_TRUE(CalibrationDb::Open(path, no_defaults));  // what an interrupted old init left
  EXPECT_FALSE(
      CalibrationDb::Open(path, Mode(OpenMode::kReadWrite))->GetProfile(kDefaultProfileName));
  Result<CalibrationDb> db = CalibrationDb::Open(path, Mode(OpenMode::kCreate));
  ASSERT_TRUE(db) << db.error().message();
  EXPECT_TRUE(db->CreateRun(kDefaultProfileName, FlowSetting::kDefault, "alice", ""));
}

}  // namespace
}  // namespace fdm::calibdb
