// What the routes added to the job store: Delete (a finished job with its history, in one
// transaction), CountByState and FindPart.
#include <gtest/gtest.h>

#include "../daemon/jobstore_test_util.h"

namespace fdm::jobstore::testing {
namespace {

class JobStoreAdditionsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    store_ = OpenStore(dir_.path().string(), &clock_);
    ASSERT_NE(store_, nullptr);
  }
  TempDir dir_;
  TestClock clock_;
  std::unique_ptr<JobStore> store_;
};

TEST_F(JobStoreAdditionsTest, DeletesFinishedJobsWithEventsAndCheckpointsKeepingParts) {
  JobStore* store = store_.get();
  const JobId done = SubmitJob(*store, "done");
  Walk(*store, done, {JobState::kSlicing, JobState::kReady, JobState::kPrinting});
  ASSERT_TRUE(store->RecordCheckpoint(done, 5, 0).ok());
  Walk(*store, done, {JobState::kDone});
  const JobId other = SubmitJob(*store, "other");
  const std::string db = store->database_path();
  ASSERT_EQ(CountRows(db, "job_events"), 6);

  ASSERT_TRUE(store->Delete(done).ok());
  EXPECT_EQ(store->Show(done).error().code(), StatusCode::kNotFound);
  EXPECT_EQ(CountRows(db, "jobs"), 1);
  EXPECT_EQ(CountRows(db, "job_events"), 1) << "only the other job's submission";
  EXPECT_EQ(CountRows(db, "checkpoints"), 0);
  EXPECT_EQ(CountRows(db, "job_parts"), 1);
  EXPECT_EQ(CountRows(db, "parts"), 2) << "stored parts stay";
  EXPECT_EQ(Names(store->parts().directory()).size(), 2u);
  EXPECT_TRUE(store->Show(other).has_value());
  EXPECT_EQ(store->IntegrityCheck().value(), "ok");

  const Status again = store->Delete(done);
  EXPECT_EQ(again.code(), StatusCode::kNotFound) << again.ToString();
}

TEST_F(JobStoreAdditionsTest, RefusesUnfinishedJobsAndWritesNothing) {
  JobStore* store = store_.get();
  const JobId id = SubmitJob(*store, "live");
  for (JobState next : {JobState::kSlicing, JobState::kReady, JobState::kPrinting,
                        JobState::kPaused, JobState::kInterrupted}) {
    const Status s = store->Delete(id);
    EXPECT_EQ(s.code(), StatusCode::kFailedPrecondition) << s.ToString();
    EXPECT_NE(s.message().find("only a done, failed or cancelled job can be deleted"),
              std::string::npos)
        << s.message();
    EXPECT_TRUE(store->Show(id).has_value());
    Walk(*store, id, {next});
  }
  Walk(*store, id, {JobState::kFailed});
  EXPECT_TRUE(store->Delete(id).ok()) << "a failed job may be deleted";
  const JobId cancelled = SubmitJob(*store, "cancelled");
  Walk(*store, cancelled, {JobState::kCancelled});
  EXPECT_TRUE(store->Delete(cancelled).ok());
}

TEST_F(JobStoreAdditionsTest, CountsJobsInEveryState) {
  JobStore* store = store_.get();
  auto counts = store->CountByState();
  ASSERT_TRUE(counts);
  ASSERT_EQ(counts->size(), std::size(kAllJobStates));
  for (const auto& [state, n] : *counts) EXPECT_EQ(n, 0) << JobStateName(state);
  SubmitJob(*store, "a");
  SubmitJob(*store, "b");
  Walk(*store, SubmitJob(*store, "c"), {JobState::kSlicing});
  counts = store->CountByState();
  ASSERT_TRUE(counts);
  EXPECT_EQ((*counts)[0], std::make_pair(JobState::kQueued, int64_t{2}));
  EXPECT_EQ((*counts)[1], std::make_pair(JobState::kSlicing, int64_t{1}));
  EXPECT_EQ((*counts)[5], std::make_pair(JobState::kDone, int64_t{0}));
}

TEST_F(JobStoreAdditionsTest, FindsStoredPartsByHash) {
  const Result<StoredPart> stored = store_->StorePart("solid a\nendsolid a\n");
  ASSERT_TRUE(stored);
  const auto found = store_->FindPart(stored->hash);
  ASSERT_TRUE(found);
  ASSERT_TRUE(found->has_value());
  EXPECT_EQ((*found)->bytes, stored->bytes);
  const auto missing = store_->FindPart("0123456789abcdef");
  ASSERT_TRUE(missing);
  EXPECT_FALSE(missing->has_value());
}

}  // namespace
}  // namespace fdm::jobstore::testing
