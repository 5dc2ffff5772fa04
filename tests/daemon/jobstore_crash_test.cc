// A writer killed with SIGKILL in the middle of a stream of checkpoints, transitions and
// submissions leaves a store that opens, passes PRAGMA integrity_check, and holds exactly a
// prefix of the stream: everything the writer was told is stored, at most the one change in
// flight besides, and no job torn (a job without its parts or its event, a checkpoint in the
// job row that its z step does not hold).
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <random>

#include <fmt/format.h>

#include "fdm/sqlite/sqlite.h"
#include "jobstore_test_util.h"

namespace fdm::jobstore {
namespace {

using testing::TempDir;

// Operation n of the stream on the first job (printing): every 10th toggles pause, every 25th
// submits a job of two new parts, the rest record checkpoint n in z step n / 7.
enum class Op { kToggle, kSubmit, kCheckpoint };
Op OpAt(int64_t n) {
  if (n % 10 == 9) return Op::kToggle;
  if (n % 25 == 0) return Op::kSubmit;
  return Op::kCheckpoint;
}

NewJob SubmissionAt(JobStore& store, int64_t n, Status& status) {
  NewJob job;
  job.name = fmt::format("job-{}", n);
  job.profile = "p";
  job.machine = "m2";
  for (int k = 0; k < 2; ++k) {
    Result<StoredPart> p = store.StorePart(fmt::format("solid {}-{}\nendsolid\n", n, k));
    if (!p) {
      status = p.error();
      return job;
    }
    job.parts.push_back({fmt::format("part-{}.stl", k), p->hash, 0, std::nullopt});
  }
  return job;
}

// The child: writes the stream, telling the parent each operation once it returned.
[[noreturn]] void Writer(const std::string& state, int ack_fd, Durability durability) {
  auto fail = [](const Status& s) {
    fmt::print(stderr, "writer: {}\n", s.ToString());
    _exit(2);
  };
  JobStoreOptions options;
  options.durability = durability;
  Result<JobStore> opened = JobStore::Open(state, options);
  if (!opened) fail(opened.error());
  JobStore& store = *opened;
  Status s;
  NewJob first = SubmissionAt(store, -1, s);
  if (!s.ok()) fail(s);
  Result<JobId> id = store.Submit(first, "writer");
  if (!id) fail(id.error());
  for (JobState to : {JobState::kSlicing, JobState::kReady, JobState::kPrinting}) {
    if (Status t = store.Transition(*id, to, "", "writer"); !t.ok()) fail(t);
  }
  bool paused = false;
  for (int64_t n = 0;; ++n) {
    switch (OpAt(n)) {
      case Op::kToggle:
        s = store.Transition(*id, paused ? JobState::kPrinting : JobState::kPaused,
                             fmt::format("op {}", n), "writer");
        paused = !paused;
        break;
      case Op::kSubmit: {
        NewJob job = SubmissionAt(store, n, s);
        if (s.ok()) s = store.Submit(job, "writer").status();
        break;
      }
      case Op::kCheckpoint:
        s = store.RecordCheckpoint(*id, static_cast<uint64_t>(n), static_cast<uint32_t>(n / 7));
        break;
    }
    if (!s.ok()) fail(s);
    if (::write(ack_fd, &n, sizeof n) != sizeof n) _exit(3);
  }
}

// What the store holds after the first `count` operations (count = n + 1 for op n).
struct Expected {
  std::optional<int64_t> checkpoint;
  int64_t toggles = 0;
  int64_t submissions = 0;
};
Expected ExpectedAfter(int64_t count) {
  Expected e;
  for (int64_t n = 0; n < count; ++n) {
    switch (OpAt(n)) {
      case Op::kToggle:
        ++e.toggles;
        break;
      case Op::kSubmit:
        ++e.submissions;
        break;
      case Op::kCheckpoint:
        e.checkpoint = n;
        break;
    }
  }
  return e;
}

// Checks the store against the stream; returns how many operations it holds.
int64_t CheckPrefix(const std::string& state, int64_t acknowledged) {
  Result<JobStore> opened = JobStore::Open(state);
  EXPECT_TRUE(opened) << opened.error().ToString();
  if (!opened) return -1;
  JobStore& store = *opened;
  EXPECT_EQ(*store.IntegrityCheck(), "ok");
  Result<sql::Connection> db = sql::Connection::Open(store.database_path(), SQLITE_OPEN_READONLY);
  EXPECT_TRUE(db);
  if (!db) return -1;
  EXPECT_EQ(*db->QueryInt("SELECT count(*) FROM pragma_foreign_key_check"), 0);
  Result<JobDetail> first = store.Show(1);
  if (!first) {
    EXPECT_LT(acknowledged, 0) << "the first job is missing though operations were acknowledged";
    return 0;
  }
  // The held prefix: the count whose expectation matches what is stored.
  const int64_t toggles = static_cast<int64_t>(first->events.size()) - 4;  // submit + 3 moves
  const std::optional<uint64_t> checkpoint =
      first->job.checkpoint ? std::optional(first->job.checkpoint->command_index) : std::nullopt;
  const int64_t submissions = *db->QueryInt("SELECT count(*) FROM jobs") - 1;
  int64_t held = -1;
  for (int64_t count = std::max<int64_t>(acknowledged + 1, 0); count <= acknowledged + 2; ++count) {
    const Expected e = ExpectedAfter(count);
    if (e.toggles == toggles && e.submissions == submissions &&
        e.checkpoint == (checkpoint ? std::optional<int64_t>(*checkpoint) : std::nullopt)) {
      held = count;
      break;
    }
  }
  EXPECT_GE(held, 0) << fmt::format(
      "not a prefix of the stream: {} acknowledged, store holds {} toggles, {} submissions, "
      "checkpoint {}",
      acknowledged + 1, toggles, submissions, checkpoint ? fmt::format("{}", *checkpoint) : "none");
  EXPECT_EQ(first->job.state, toggles % 2 ? JobState::kPaused : JobState::kPrinting);
  // The job row's checkpoint is the one its z step holds.
  if (first->job.checkpoint) {
    bool found = false;
    for (const Checkpoint& c : first->steps) {
      if (c.z_step == first->job.checkpoint->z_step) {
        found = c.command_index == first->job.checkpoint->command_index;
      }
    }
    EXPECT_TRUE(found) << "the job row and its z steps disagree";
  }
  // Every submitted job is whole: its two parts, on disk with their bytes, and its event.
  for (JobId id = 2; id <= submissions + 1; ++id) {
    Result<JobDetail> d = store.Show(id);
    EXPECT_TRUE(d);
    if (!d) continue;
    EXPECT_EQ(d->parts.size(), 2u) << "job " << id;
    EXPECT_EQ(d->events.size(), 1u) << "job " << id;
    for (const JobPart& p : d->parts) {
      EXPECT_EQ(std::filesystem::file_size(store.parts().PathOf(p.hash)), p.bytes);
    }
  }
  return held;
}

// Ten rounds: fork a writer with `durability`, kill it, check what it left.
void KillWriterTenTimes(Durability durability, uint32_t seed) {
  std::mt19937 random(seed);
  for (int round = 0; round < 10; ++round) {
    SCOPED_TRACE(fmt::format("round {}", round));
    TempDir dir;
    const std::string state = (dir.path() / "state").string();
    int fds[2];
    ASSERT_EQ(::pipe(fds), 0);
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      ::close(fds[0]);
      Writer(state, fds[1], durability);
    }
    ::close(fds[1]);
    // Kill after a random number of acknowledged operations (0: during the set-up).
    const int64_t kill_after = std::uniform_int_distribution<int64_t>(0, 150)(random);
    int64_t acknowledged = -1, n = 0;
    bool killed = false;
    if (kill_after == 0) {
      ::usleep(std::uniform_int_distribution<int>(0, 20'000)(random));
      ::kill(child, SIGKILL);
      killed = true;
    }
    while (::read(fds[0], &n, sizeof n) == sizeof n) {
      acknowledged = n;
      if (!killed && n + 1 >= kill_after) {
        ::kill(child, SIGKILL);
        killed = true;
      }
    }
    ::close(fds[0]);
    int status = 0;
    ASSERT_EQ(::waitpid(child, &status, 0), child);
    ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL)
        << "the writer ended by itself (status " << status << ")";
    const int64_t held = CheckPrefix(state, acknowledged);
    EXPECT_GE(held, acknowledged + 1) << "an acknowledged operation was lost";
  }
}

TEST(JobStoreCrash, KilledWriterLeavesAPrefixTenTimes) {
  KillWriterTenTimes(Durability::kPowerLoss, 20261216);
}

TEST(JobStoreCrash, KilledWriterLosesNothingWithProcessCrashDurability) {
  KillWriterTenTimes(Durability::kProcessCrash, 1216);
}

}  // namespace
}  // namespace fdm::jobstore
