// Several processes on one database file: a reader beside a writer, two writers, a writer killed
// in the middle of a transaction, an init killed halfway, and readers of other users.
#include <grp.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <dirent.h>

#include <algorithm>
#include <chrono>
#include <limits>
#include <random>
#include <thread>

#include "fdm/calibdb/database.h"
#include "fdm/calibdb/defaults.h"
#include "fdm/calibdb/stored_flow_model.h"
#include "test_util.h"

namespace fdm::calibdb {
namespace {

using testing::RawDb;
using testing::TempDir;

const std::string kProfile = kDefaultProfileName;

std::vector<Measurement> Batch(int n, const std::string& tag) {
  std::vector<Measurement> out;
  for (int i = 0; i < n; ++i) {
    Measurement m;
    m.thickness = Length::In(0.0075);
    m.flow_mm3_per_s = 1.0 + 0.001 * (i % 500);
    m.width = Length::Mm(0.35 + 0.0001 * (i % 500));
    m.position = tag;
    out.push_back(std::move(m));
  }
  return out;
}

int64_t MakeRun(const std::string& path) {
  Result<CalibrationDb> db = CalibrationDb::Open(path);
  EXPECT_TRUE(db) << db.error().message();
  if (!db) return 0;
  Result<CalibrationRun> run = db->CreateRun(kProfile, FlowSetting::kDefault, "alice", "");
  EXPECT_TRUE(run);
  return run ? run->id : 0;
}

// Runs `body` in a child process; its return value is the child's exit code.
pid_t Spawn(const std::function<int()>& body) {
  pid_t pid = ::fork();
  if (pid == 0) ::_exit(body());
  return pid;
}

int ExitCode(pid_t pid) {
  int status = 0;
  if (::waitpid(pid, &status, 0) != pid) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// Adds `batches` batches of 5 measurements, each in its own transaction. 0 when all succeeded.
int Writer(const std::string& path, int64_t run, int batches, const std::string& tag) {
  Result<CalibrationDb> db = CalibrationDb::Open(path);
  if (!db) return 2;
  for (int b = 0; b < batches; ++b) {
    if (!db->AddMeasurements(run, Batch(5, tag), "writer")) return 3;
  }
  return 0;
}

TEST(Processes, AReaderAndAWriterAtOnceBothSucceed) {
  TempDir dir;
  const std::string path = dir.File("c.sqlite");
  const int64_t run = MakeRun(path);
  Result<CalibrationDb> db = CalibrationDb::Open(path);
  ASSERT_TRUE(db);
  int go[2];
  ASSERT_EQ(::pipe(go), 0);
  const pid_t writer = Spawn([&] {
    char c;
    if (::read(go[0], &c, 1) != 1) return 4;
    return Writer(path, run, 300, "w");
  });
  ASSERT_GT(writer, 0);
  int reads = 0, failures = 0, torn = 0;
  size_t last = 0;
  int status = 0;
  (void)!::write(go[1], "x", 1);  // the writer starts now, while this process reads
  do {
    Result<std::vector<Measurement>> ms = db->ListMeasurements(run);
    Result<std::unique_ptr<StoredFlowModel>> model = LoadFlowModel(*db, kProfile);
    if (!ms || !model) {
      ++failures;
      continue;
    }
    ++reads;
    // Each batch is one transaction, so a reader sees whole batches only, never fewer rows.
    if (ms->size() % 5 != 0 || ms->size() < last) ++torn;
    last = ms->size();
  } while (::waitpid(writer, &status, WNOHANG) == 0);
  ::close(go[0]);
  ::close(go[1]);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << "the writer failed";
  EXPECT_EQ(failures, 0);
  EXPECT_EQ(torn, 0);
  EXPECT_GT(reads, 0);
  EXPECT_EQ(db->ListMeasurements(run)->size(), 1500u);
}

TEST(Processes, TwoWritersAtOnceBothSucceed) {
  TempDir dir;
  const std::string path = dir.File("c.sqlite");
  const int64_t run = MakeRun(path);
  const pid_t a = Spawn([&] { return Writer(path, run, 100, "a"); });
  const pid_t b = Spawn([&] { return Writer(path, run, 100, "b"); });
  EXPECT_EQ(ExitCode(a), 0);
  EXPECT_EQ(ExitCode(b), 0);
  RawDb raw(path);
  EXPECT_EQ(raw.Int("SELECT count(*) FROM measurements WHERE position = 'a'"), 500);
  EXPECT_EQ(raw.Int("SELECT count(*) FROM measurements WHERE position = 'b'"), 500);
  EXPECT_EQ(raw.Int("SELECT count(*) FROM audit_log WHERE action = 'add-measurements'"), 200);
}

struct timespec WalMtime(const std::string& path) {
  struct stat st {};
  if (::stat((path + "-wal").c_str(), &st) != 0) return {};
  return st.st_mtim;
}

bool Same(const struct timespec& a, const struct timespec& b) {
  return a.tv_sec == b.tv_sec && a.tv_nsec == b.tv_nsec;
}

TEST(Processes, AWriterKilledMidTransactionLeavesTheWholeChangeOrNone) {
  TempDir dir;
  const std::string path = dir.File("c.sqlite");
  const int64_t run = MakeRun(path);
  constexpr int kRows = 150000;  // several times SQLite's page cache, so pages spill to the WAL
  constexpr int kRounds = 4;
  std::mt19937 rng(20261213);
  int killed_mid_write = 0;
  for (int round = 0; round < kRounds; ++round) {
    const std::string tag = "round " + std::to_string(round);
    const std::vector<Measurement> batch = Batch(kRows, tag);
    int ready[2];
    ASSERT_EQ(::pipe(ready), 0);
    const pid_t child = Spawn([&] {
      Result<CalibrationDb> db = CalibrationDb::Open(path);
      if (!db) return 2;
      (void)!::write(ready[1], "x", 1);
      return db->AddMeasurements(run, batch, "doomed") ? 0 : 3;
    });
    ASSERT_GT(child, 0);
    ::close(ready[1]);
    char c;
    ASSERT_EQ(::read(ready[0], &c, 1), 1);
    ::close(ready[0]);
    // Wait until the transaction writes to the WAL, then let it run a little longer.
    const struct timespec before = WalMtime(path);
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    int status = 0;
    bool exited = false;
    while (Same(WalMtime(path), before) && std::chrono::steady_clock::now() < deadline) {
      if (::waitpid(child, &status, WNOHANG) == child) {
        exited = true;
        break;
      }
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    if (!exited) {
      std::this_thread::sleep_for(std::chrono::milliseconds(rng() % 40));
      ::kill(child, SIGKILL);
      ::waitpid(child, &status, 0);
    }

    RawDb raw(path);
    EXPECT_EQ(raw.Text("PRAGMA integrity_check"), "ok") << tag;
    const int64_t rows =
        raw.Int("SELECT count(*) FROM measurements WHERE position = '" + tag + "'");
    EXPECT_TRUE(rows == 0 || rows == kRows) << tag << ": " << rows << " rows";
    // Killed after its transaction had written to the WAL, and none of it is there.
    if (!exited && WIFSIGNALED(status) && !Same(WalMtime(path), before) && rows == 0) {
      ++killed_mid_write;
    }
  }
  EXPECT_GE(killed_mid_write, 1) << "no round was killed in the middle of its write";
  // Whole changes only: every batch that is there has its audit entry, and nothing else.
  RawDb raw(path);
  EXPECT_EQ(raw.Int("SELECT count(*) FROM measurements") % kRows, 0);
  EXPECT_EQ(raw.Int("SELECT count(*) FROM measurements") / kRows,
            raw.Int("SELECT count(*) FROM audit_log WHERE operator = 'doomed'"));
  // And the file takes new writes.
  Result<CalibrationDb> db = CalibrationDb::Open(path);
  ASSERT_TRUE(db) << db.error().message();
  EXPECT_TRUE(db->AddMeasurements(run, Batch(3, "after"), "alice"));
  EXPECT_EQ(RawDb(path).Text("PRAGMA integrity_check"), "ok");
}

TEST(Processes, InitKilledHalfwayLeavesNoDatabaseOrAWholeOne) {
  TempDir dir;
  // How long one init takes here, to spread the kills over it.
  // The fastest of three, so a slow first one (a cold cache, a busy machine) does not push the
  // kills past the end of the inits they are meant to interrupt.
  int64_t init_us = std::numeric_limits<int64_t>::max();
  for (int i = 0; i < 3; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    ASSERT_TRUE(CalibrationDb::Open(dir.File("timing" + std::to_string(i) + ".sqlite")));
    init_us = std::min<int64_t>(init_us, std::chrono::duration_cast<std::chrono::microseconds>(
                                             std::chrono::steady_clock::now() - t0)
                                             .count());
  }
  constexpr int kRounds = 24;
  int killed = 0;
  for (int round = 0; round < kRounds; ++round) {
    const std::string path = dir.File("c" + std::to_string(round) + ".sqlite");
    int ready[2];
    ASSERT_EQ(::pipe(ready), 0);
    const pid_t child = Spawn([&] {
      (void)!::write(ready[1], "x", 1);
      return CalibrationDb::Open(path) ? 0 : 2;
    });
    ASSERT_GT(child, 0);
    ::close(ready[1]);
    char c;
    ASSERT_EQ(::read(ready[0], &c, 1), 1);
    ::close(ready[0]);
    std::this_thread::sleep_for(std::chrono::microseconds(init_us * round / kRounds));
    ::kill(child, SIGKILL);
    int status = 0;
    ::waitpid(child, &status, 0);
    if (WIFSIGNALED(status)) ++killed;
    // All or nothing: no schema, or the schema with its defaults.
    struct stat st {};
    if (::stat(path.c_str(), &st) == 0 && st.st_size > 0) {
      RawDb raw(path);
      const int64_t version = raw.Int("PRAGMA user_version");
      EXPECT_TRUE(version == 0 || version == 4) << "round " << round << ": version " << version;
      if (version == 4) {
        EXPECT_EQ(raw.Int("SELECT count(*) FROM profiles"), 1) << "round " << round;
        EXPECT_EQ(raw.Int("SELECT count(*) FROM activations"), 1) << "round " << round;
      }
    }
    // The next init finishes the job, and the default profile takes runs.
    Result<CalibrationDb> db = CalibrationDb::Open(path);
    ASSERT_TRUE(db) << "round " << round << ": " << db.error().message();
    EXPECT_TRUE(db->CreateRun(kProfile, FlowSetting::kDefault, "alice", "")) << "round " << round;
  }
  // The kills are spread over one init's time, and a busy machine makes the children slower or
  // faster than the timing: a quarter interrupted shows the kills land inside init.
  EXPECT_GE(killed, kRounds / 4) << "the kills came after init had finished";
}

// Runs `body` as user `uid` (group `uid` too) in a child process.
pid_t SpawnAs(uid_t uid, const std::function<int()>& body) {
  return Spawn([&] {
    if (::setgroups(0, nullptr) != 0 || ::setgid(uid) != 0 || ::setuid(uid) != 0) return 90;
    return body();
  });
}

// What a reader does: the active model, the history and an export. 0 when all worked.
int ReadEverything(const std::string& path) {
  OpenOptions ro;
  ro.mode = OpenMode::kReadOnly;
  Result<CalibrationDb> db = CalibrationDb::Open(path, ro);
  if (!db) return 10;
  if (!LoadFlowModel(*db, kProfile)) return 11;
  if (!db->History({})) return 12;
  if (!db->Export(kProfile)) return 13;
  return 0;
}

// Names of the files in `dir` owned by `uid`.
std::string FilesOwnedBy(const std::string& dir, uid_t uid) {
  std::string out;
  DIR* d = ::opendir(dir.c_str());
  while (dirent* e = d ? ::readdir(d) : nullptr) {
    struct stat st {};
    if (::stat((dir + "/" + e->d_name).c_str(), &st) == 0 && st.st_uid == uid &&
        S_ISREG(st.st_mode)) {
      out += std::string(e->d_name) + " ";
    }
  }
  if (d) ::closedir(d);
  return out;
}

constexpr uid_t kOwner = 4242;   // the database's owner
constexpr uid_t kReader = 4343;  // another user who reads it

TEST(Processes, AnotherUsersReaderLeavesNothingTheOwnerCannotUse) {
  if (::geteuid() != 0) GTEST_SKIP() << "needs root to act as two users";
  TempDir dir;
  ASSERT_EQ(::chmod(dir.path().c_str(), 01777), 0);  // a shared folder, like /tmp
  const std::string path = dir.File("c.sqlite");
  ASSERT_EQ(ExitCode(SpawnAs(kOwner, [&] { return CalibrationDb::Open(path) ? 0 : 2; })), 0);
  // With the writer's -wal and -shm in place, and without them (a database last written by a
  // program that removed them).
  for (bool remove_side_files : {false, true}) {
    if (remove_side_files) {
      ::unlink((path + "-wal").c_str());
      ::unlink((path + "-shm").c_str());
    }
    EXPECT_EQ(ExitCode(SpawnAs(kReader, [&] { return ReadEverything(path); })), 0);
    EXPECT_EQ(FilesOwnedBy(dir.path(), kReader), "") << "the reader created files";
    EXPECT_EQ(ExitCode(SpawnAs(kOwner, [&] { return MakeRun(path) > 0 ? 0 : 3; })), 0)
        << "the owner cannot write after another user read";
  }
}

TEST(Processes, ADatabaseInAFolderTheReaderCannotWriteIsReadable) {
  if (::geteuid() != 0) GTEST_SKIP() << "needs root to act as a user without write access";
  TempDir dir;
  ASSERT_EQ(::chmod(dir.path().c_str(), 0755), 0);  // root's folder: read-only for the reader
  const std::string path = dir.File("c.sqlite");
  ASSERT_GT(MakeRun(path), 0);
  for (bool remove_side_files : {false, true}) {
    if (remove_side_files) {
      ::unlink((path + "-wal").c_str());
      ::unlink((path + "-shm").c_str());
    }
    EXPECT_EQ(ExitCode(SpawnAs(kReader, [&] { return ReadEverything(path); })), 0)
        << (remove_side_files ? "without" : "with") << " -wal and -shm";
  }
}

}  // namespace
}  // namespace fdm::calibdb
