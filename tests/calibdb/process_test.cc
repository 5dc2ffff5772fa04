// Several processes on one database file: a reader beside a writer, two writers, and a writer
// killed in the middle of a transaction.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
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

}  // namespace
}  // namespace fdm::calibdb
