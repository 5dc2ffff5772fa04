// The job store on real SQLite files: submission, checkpoints, listing and paging, the next
// runnable job, recovery at startup, and what it refuses to open.
#include "fdm/jobstore/job_store.h"

#include <gtest/gtest.h>

#include <fmt/format.h>

#include "fdm/common/atomic_file.h"
#include "fdm/sqlite/sqlite.h"
#include "jobstore_test_util.h"

namespace fdm::jobstore {
namespace {

using testing::CountRows;
using testing::OnePartJob;
using testing::OpenStore;
using testing::SubmitJob;
using testing::TempDir;
using testing::TestClock;
using testing::Walk;

ListQuery Query(std::vector<JobState> states, std::optional<std::string> machine = std::nullopt,
                size_t limit = 100) {
  ListQuery q;
  q.states = std::move(states);
  q.machine = std::move(machine);
  q.limit = limit;
  return q;
}

void ToPrinting(JobStore& store, JobId id) {
  Walk(store, id, {JobState::kSlicing, JobState::kReady, JobState::kPrinting});
}

TEST(JobStore, SubmittedJobIsShownWithItsPartsAndEvent) {
  TempDir dir;
  TestClock clock;
  auto store = OpenStore(dir.path().string(), &clock);
  ASSERT_TRUE(store);
  NewJob job = OnePartJob(*store, "bracket");
  Result<StoredPart> second = store->StorePart("solid two\nendsolid two\n");
  ASSERT_TRUE(second);
  job.parts.push_back({"two.stl", second->hash, 0, std::array<double, 3>{10, 20, 0}});
  job.method = "conventional";
  job.priority = 5;
  job.not_before_unix_ms = clock.now_ms + 3'600'000;
  Result<JobId> id = store->Submit(job, "alice");
  ASSERT_TRUE(id) << id.error().ToString();

  Result<JobDetail> d = store->Show(*id);
  ASSERT_TRUE(d);
  EXPECT_EQ(d->job.name, "bracket");
  EXPECT_EQ(d->job.state, JobState::kQueued);
  EXPECT_EQ(d->job.method, "conventional");
  EXPECT_EQ(d->job.profile, "p400-t12-270-70-raster");
  EXPECT_EQ(d->job.machine, "m1");
  EXPECT_EQ(d->job.priority, 5);
  EXPECT_EQ(d->job.not_before_unix_ms, job.not_before_unix_ms);
  EXPECT_EQ(d->job.created_unix_ms, clock.now_ms);
  EXPECT_EQ(d->job.part_count, 2u);
  ASSERT_EQ(d->parts.size(), 2u);
  EXPECT_EQ(d->parts[0].name, "bracket.stl");
  EXPECT_FALSE(d->parts[0].corner_mm);
  EXPECT_EQ(d->parts[1].hash, second->hash);
  EXPECT_EQ(d->parts[1].bytes, second->bytes);
  EXPECT_EQ(d->parts[1].corner_mm, (std::array<double, 3>{10, 20, 0}));
  ASSERT_EQ(d->events.size(), 1u);
  EXPECT_FALSE(d->events[0].from);
  EXPECT_EQ(d->events[0].to, JobState::kQueued);
  EXPECT_EQ(d->events[0].actor, "alice");
  EXPECT_EQ(d->events[0].reason, "submitted");
}

TEST(JobStore, RefusedSubmissionsNameTheProblemAndWriteNothing) {
  TempDir dir;
  TestClock clock;
  JobStoreOptions options;
  options.max_parts_bytes = 100;
  auto store = OpenStore(dir.path().string(), &clock, options);
  ASSERT_TRUE(store);
  const NewJob good = OnePartJob(*store, "p");
  struct Case {
    std::string what;
    std::function<void(NewJob&)> change;
    StatusCode code;
  };
  const Case cases[] = {
      {"method 'adaptive'", [](NewJob& j) { j.method = "adaptive"; }, StatusCode::kInvalidArgument},
      {"priority 1001", [](NewJob& j) { j.priority = 1001; }, StatusCode::kInvalidArgument},
      {"at least one part", [](NewJob& j) { j.parts.clear(); }, StatusCode::kInvalidArgument},
      {"no stored part 0123456789abcdef", [](NewJob& j) { j.parts[0].hash = "0123456789abcdef"; },
       StatusCode::kNotFound},
      {"is not a part hash", [](NewJob& j) { j.parts[0].hash = "../../etc/passwd"; },
       StatusCode::kInvalidArgument},
      {"control character", [](NewJob& j) { j.parts[0].name = "a\nb"; },
       StatusCode::kInvalidArgument},
      {"the job's name is empty", [](NewJob& j) { j.name.clear(); }, StatusCode::kInvalidArgument},
      {"over the limit of 100 bytes",
       [](NewJob& j) {
         for (int i = 0; i < 10; ++i) j.parts.push_back(j.parts[0]);
       },
       StatusCode::kOutOfRange},
      {"outside -10000 to 10000 mm",
       [](NewJob& j) {
         j.parts[0].corner_mm = std::array<double, 3>{0, 1e6, 0};
       },
       StatusCode::kInvalidArgument},
  };
  for (const Case& c : cases) {
    NewJob job = good;
    c.change(job);
    Result<JobId> id = store->Submit(job, "test");
    ASSERT_FALSE(id) << c.what;
    EXPECT_EQ(id.error().code(), c.code) << id.error().ToString();
    EXPECT_NE(id.error().message().find(c.what), std::string::npos) << id.error().message();
  }
  EXPECT_EQ(CountRows(store->database_path(), "jobs"), 0);
  EXPECT_EQ(CountRows(store->database_path(), "job_events"), 0);
  EXPECT_TRUE(store->Submit(good, "test"));
}

TEST(JobStore, CheckpointsKeepTheLastCommandOfEachZStep) {
  TempDir dir;
  TestClock clock;
  auto store = OpenStore(dir.path().string(), &clock);
  ASSERT_TRUE(store);
  const JobId id = SubmitJob(*store, "p");
  Status early = store->RecordCheckpoint(id, 1, 0);
  EXPECT_EQ(early.code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(early.message().find("job 1 is queued"), std::string::npos) << early.message();
  ToPrinting(*store, id);
  for (uint64_t c = 0; c < 30; ++c) {
    clock.now_ms += 10;
    ASSERT_TRUE(store->RecordCheckpoint(id, c, static_cast<uint32_t>(c / 10)).ok());
  }
  Walk(*store, id, {JobState::kPaused});
  ASSERT_TRUE(store->RecordCheckpoint(id, 30, 3).ok()) << "a paused machine may still report";
  Result<JobDetail> d = store->Show(id);
  ASSERT_TRUE(d);
  ASSERT_TRUE(d->job.checkpoint);
  EXPECT_EQ(d->job.checkpoint->command_index, 30u);
  EXPECT_EQ(d->job.updated_unix_ms, d->events.back().at_unix_ms) << "a checkpoint is no event";
  EXPECT_EQ(d->job.checkpoint->z_step, 3u);
  EXPECT_EQ(d->job.checkpoint->at_unix_ms, clock.now_ms);
  ASSERT_EQ(d->steps.size(), 4u);
  for (uint32_t z = 0; z < 3; ++z) {
    EXPECT_EQ(d->steps[z].z_step, z);
    EXPECT_EQ(d->steps[z].command_index, z * 10 + 9);
  }
  Walk(*store, id, {JobState::kInterrupted});
  ASSERT_TRUE(store->RecordCheckpoint(id, 31, 3).ok())
      << "the machine says where it is before an interrupted job resumes";
  Walk(*store, id, {JobState::kPrinting, JobState::kDone});
  EXPECT_EQ(store->RecordCheckpoint(id, 32, 3).code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(store->RecordCheckpoint(99, 1, 0).code(), StatusCode::kNotFound);
}

TEST(JobStore, ListPagesNewestFirstAndFilters) {
  TempDir dir;
  TestClock clock;
  auto store = OpenStore(dir.path().string(), &clock);
  ASSERT_TRUE(store);
  std::vector<JobId> ids;
  for (int i = 0; i < 25; ++i) {
    ids.push_back(SubmitJob(*store, fmt::format("j{}", i), i % 2 ? "m2" : "m1"));
    if (i % 5 == 0) Walk(*store, ids.back(), {JobState::kCancelled});
  }
  std::vector<JobId> seen;
  ListQuery q;
  q.limit = 10;
  for (int page = 0; page < 5; ++page) {
    Result<ListPage> p = store->List(q);
    ASSERT_TRUE(p);
    for (const JobRecord& j : p->jobs) seen.push_back(j.id);
    if (!p->next_before) break;
    q.before = p->next_before;
    SubmitJob(*store, "arrived between pages");  // newer: on no later page
  }
  EXPECT_EQ(seen, std::vector<JobId>(ids.rbegin(), ids.rend()));

  Result<ListPage> m2 = store->List(Query({}, "m2"));
  ASSERT_TRUE(m2);
  EXPECT_EQ(m2->jobs.size(), 12u);  // the jobs submitted between pages are on m1
  EXPECT_FALSE(m2->next_before);
  for (const JobRecord& j : m2->jobs) EXPECT_EQ(j.machine, "m2");

  Result<ListPage> cancelled = store->List(Query({JobState::kCancelled}));
  ASSERT_TRUE(cancelled);
  ASSERT_EQ(cancelled->jobs.size(), 5u);
  EXPECT_EQ(cancelled->jobs.front().id, ids[20]);

  Result<ListPage> both = store->List(Query({JobState::kCancelled, JobState::kQueued}, "m1"));
  ASSERT_TRUE(both);
  EXPECT_EQ(both->jobs.size(), 15u);  // 13 and the 2 submitted between the 3 pages

  EXPECT_EQ(store->List(Query({}, std::nullopt, 0)).error().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(store->List(Query({}, std::nullopt, kMaxListLimit + 1)).error().code(),
            StatusCode::kInvalidArgument);
}

TEST(JobStore, NextRunnableByPriorityThenAgeOnceDueAndThePlateIsClear) {
  TempDir dir;
  TestClock clock;
  auto store = OpenStore(dir.path().string(), &clock);
  ASSERT_TRUE(store);
  auto ready = [&](const std::string& name, int priority, std::optional<int64_t> not_before,
                   const std::string& machine = "m1") {
    NewJob job = OnePartJob(*store, name, machine);
    job.priority = priority;
    job.not_before_unix_ms = not_before;
    Result<JobId> id = store->Submit(job, "test");
    EXPECT_TRUE(id);
    Walk(*store, *id, {JobState::kSlicing, JobState::kReady});
    return *id;
  };
  const JobId low = ready("low", 0, std::nullopt);
  const JobId high_later = ready("high-later", 9, clock.now_ms + 60'000);
  const JobId high_old = ready("high-old", 5, std::nullopt);
  const JobId high_new = ready("high-new", 5, std::nullopt);
  SubmitJob(*store, "queued-only", "m1", 100);  // not sliced: never runnable
  ready("other-machine", 100, std::nullopt, "m2");

  Result<NextRunnable> n = store->Next("m1", /*require_plate_clear=*/true);
  ASSERT_TRUE(n);
  EXPECT_FALSE(n->job) << "a machine never confirmed clear counts as not clear";
  EXPECT_TRUE(n->waiting_for_plate);
  ASSERT_TRUE(store->ConfirmPlateClear("m1", "operator").ok());

  n = store->Next("m1", true);
  ASSERT_TRUE(n && n->job);
  EXPECT_EQ(n->job->id, high_old) << "priority first, then the older job";
  EXPECT_EQ(n->wake_at_unix_ms, clock.now_ms + 60'000);

  Walk(*store, high_old, {JobState::kPrinting});
  n = store->Next("m1", false);
  ASSERT_TRUE(n);
  EXPECT_FALSE(n->job) << "the machine is busy";
  EXPECT_EQ(n->busy_with, high_old);
  Walk(*store, high_old, {JobState::kDone});
  EXPECT_FALSE(*store->PlateClear("m1")) << "printing left a part on the plate";

  n = store->Next("m1", true);
  ASSERT_TRUE(n);
  EXPECT_FALSE(n->job);
  EXPECT_TRUE(n->waiting_for_plate);
  n = store->Next("m1", false);
  ASSERT_TRUE(n && n->job) << "the policy may waive the plate gate";
  EXPECT_EQ(n->job->id, high_new);

  ASSERT_TRUE(store->ConfirmPlateClear("m1", "operator").ok());
  clock.now_ms += 60'000;
  n = store->Next("m1", true);
  ASSERT_TRUE(n && n->job);
  EXPECT_EQ(n->job->id, high_later) << "due now, and the highest priority";
  EXPECT_FALSE(n->wake_at_unix_ms);
  Walk(*store, high_later, {JobState::kCancelled});
  Walk(*store, high_new, {JobState::kCancelled});
  n = store->Next("m1", true);
  ASSERT_TRUE(n && n->job);
  EXPECT_EQ(n->job->id, low);
  ASSERT_TRUE(store->ConfirmPlateClear("m2", "operator").ok());
  n = store->Next("m2", true);
  ASSERT_TRUE(n && n->job);
  EXPECT_EQ(n->job->name, "other-machine");
  n = store->Next("m3", true);
  ASSERT_TRUE(n);
  EXPECT_FALSE(n->job);
  EXPECT_FALSE(n->waiting_for_plate) << "nothing is ready for m3";
}

TEST(JobStore, RecoveryRequeuesSlicingAndInterruptsPrinting) {
  TempDir dir;
  TestClock clock;
  JobId slicing, printing, paused, ready, done;
  {
    auto store = OpenStore(dir.path().string(), &clock);
    ASSERT_TRUE(store);
    slicing = SubmitJob(*store, "slicing");
    Walk(*store, slicing, {JobState::kSlicing});
    printing = SubmitJob(*store, "printing");
    ToPrinting(*store, printing);
    ASSERT_TRUE(store->RecordCheckpoint(printing, 1234, 17).ok());
    paused = SubmitJob(*store, "paused", "m2");
    ToPrinting(*store, paused);
    Walk(*store, paused, {JobState::kPaused});
    ready = SubmitJob(*store, "ready", "m3");
    Walk(*store, ready, {JobState::kSlicing, JobState::kReady});
    done = SubmitJob(*store, "done", "m3");
    ToPrinting(*store, done);
    Walk(*store, done, {JobState::kDone});
  }  // fdmd stops without a word
  clock.now_ms += 5000;
  auto store = OpenStore(dir.path().string(), &clock);
  ASSERT_TRUE(store);
  Result<std::vector<RecoveredJob>> r = store->RecoverAfterRestart("fdmd");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->size(), 2u);
  EXPECT_EQ((*r)[0].id, slicing);
  EXPECT_EQ((*r)[0].to, JobState::kQueued);
  EXPECT_EQ((*r)[1].id, printing);
  EXPECT_EQ((*r)[1].to, JobState::kInterrupted);
  auto state = [&](JobId id) { return store->Show(id)->job.state; };
  EXPECT_EQ(state(paused), JobState::kPaused);
  EXPECT_EQ(state(ready), JobState::kReady);
  EXPECT_EQ(state(done), JobState::kDone);
  Result<JobDetail> d = store->Show(printing);
  ASSERT_TRUE(d && d->job.checkpoint);
  EXPECT_EQ(d->job.checkpoint->command_index, 1234u) << "the checkpoint survives the restart";
  EXPECT_EQ(d->events.back().actor, "fdmd");
  EXPECT_EQ(d->events.back().at_unix_ms, clock.now_ms);
  EXPECT_NE(d->events.back().reason.find("restarted while printing"), std::string::npos);
  Result<std::vector<RecoveredJob>> again = store->RecoverAfterRestart("fdmd");
  ASSERT_TRUE(again);
  EXPECT_TRUE(again->empty()) << "recovery is idempotent";
  // An interrupted job resumes from its checkpoint.
  EXPECT_TRUE(store->Transition(printing, JobState::kPrinting, "", "operator").ok());
}

TEST(JobStore, ReopeningKeepsEverythingAndTheSchemaVersion) {
  TempDir dir;
  TestClock clock;
  JobId id;
  {
    auto store = OpenStore(dir.path().string(), &clock);
    ASSERT_TRUE(store);
    id = SubmitJob(*store, "kept");
  }
  auto store = OpenStore(dir.path().string(), &clock);
  ASSERT_TRUE(store);
  EXPECT_EQ(store->Show(id)->job.name, "kept");
  EXPECT_EQ(*store->IntegrityCheck(), "ok");
  Result<sql::Connection> db = sql::Connection::Open(store->database_path(), SQLITE_OPEN_READONLY);
  ASSERT_TRUE(db);
  EXPECT_EQ(*db->QueryInt("PRAGMA user_version"), kJobStoreSchemaVersion);
  EXPECT_EQ(*db->QueryText("PRAGMA journal_mode"), "wal");
}

TEST(JobStore, TwoConnectionsShareTheStore) {
  TempDir dir;
  TestClock clock;
  auto daemon = OpenStore(dir.path().string(), &clock);
  auto other = OpenStore(dir.path().string(), &clock);
  ASSERT_TRUE(daemon && other);
  const JobId id = SubmitJob(*daemon, "shared");
  Result<ListPage> seen = other->List(ListQuery());
  ASSERT_TRUE(seen);
  ASSERT_EQ(seen->jobs.size(), 1u);
  Walk(*other, id, {JobState::kSlicing});
  Status stale = daemon->Transition(id, JobState::kSlicing, "", "daemon");
  EXPECT_EQ(stale.code(), StatusCode::kFailedPrecondition)
      << "the state is read inside the writer's transaction, never from a stale copy";
  EXPECT_EQ(daemon->Show(id)->events.size(), 2u);
}

TEST(JobStore, AnEmptyFileBecomesAStoreAndAFileAsStateDirectoryIsRefused) {
  TempDir dir;
  ASSERT_TRUE(WriteFileAtomically(dir.File("jobs.sqlite"), "").ok());
  Result<JobStore> store = JobStore::Open(dir.path().string());
  ASSERT_TRUE(store) << store.error().ToString();
  EXPECT_EQ(*store->IntegrityCheck(), "ok");

  ASSERT_TRUE(WriteFileAtomically(dir.File("a-file"), "x").ok());
  Result<JobStore> file = JobStore::Open(dir.File("a-file"));
  ASSERT_FALSE(file);
  EXPECT_EQ(file.error().code(), StatusCode::kIoError);
  EXPECT_NE(file.error().message().find("cannot create the state directory"), std::string::npos)
      << file.error().message();
}

TEST(JobStore, AnotherProgramsDatabaseIsRefusedUnchanged) {
  TempDir dir;
  const std::string path = dir.File("jobs.sqlite");
  {
    Result<sql::Connection> db =
        sql::Connection::Open(path, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
    ASSERT_TRUE(db);
    ASSERT_TRUE(db->Exec("CREATE TABLE notes (text TEXT)").ok());
  }
  Result<JobStore> store = JobStore::Open(dir.path().string());
  ASSERT_FALSE(store);
  EXPECT_EQ(store.error().code(), StatusCode::kDataError);
  EXPECT_NE(store.error().message().find("not an fdmd job store"), std::string::npos);
  Result<sql::Connection> db = sql::Connection::Open(path, SQLITE_OPEN_READONLY);
  ASSERT_TRUE(db);
  EXPECT_EQ(*db->QueryText("PRAGMA journal_mode"), "delete") << "the file was changed";
}

TEST(JobStore, ANewerSchemaIsRefused) {
  TempDir dir;
  {
    Result<JobStore> store = JobStore::Open(dir.path().string());
    ASSERT_TRUE(store);
  }
  {
    Result<sql::Connection> db =
        sql::Connection::Open(dir.File("jobs.sqlite"), SQLITE_OPEN_READWRITE);
    ASSERT_TRUE(db);
    ASSERT_TRUE(db->Exec(fmt::format("PRAGMA user_version = {}", kJobStoreSchemaVersion + 1)).ok());
  }
  Result<JobStore> store = JobStore::Open(dir.path().string());
  ASSERT_FALSE(store);
  EXPECT_EQ(store.error().code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(store.error().message().find("newer than this fdmd knows"), std::string::npos)
      << store.error().message();
}

}  // namespace
}  // namespace fdm::jobstore
