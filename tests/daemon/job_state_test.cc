// The transition table: every legal transition is taken by a real store and writes its event; a
// sample of illegal ones is refused with the job, its state and the state asked for, and writes
// nothing.
#include "fdm/jobstore/job_state.h"

#include <gtest/gtest.h>

#include <map>
#include <vector>

#include "jobstore_test_util.h"

namespace fdm::jobstore {
namespace {

using testing::OpenStore;
using testing::SubmitJob;
using testing::TempDir;
using testing::TestClock;
using testing::Walk;

// A path of legal transitions from queued to `state`.
std::vector<JobState> PathTo(JobState state) {
  using S = JobState;
  static const std::map<S, std::vector<S>> paths = {
      {S::kQueued, {}},
      {S::kSlicing, {S::kSlicing}},
      {S::kReady, {S::kSlicing, S::kReady}},
      {S::kPrinting, {S::kSlicing, S::kReady, S::kPrinting}},
      {S::kPaused, {S::kSlicing, S::kReady, S::kPrinting, S::kPaused}},
      {S::kDone, {S::kSlicing, S::kReady, S::kPrinting, S::kDone}},
      {S::kFailed, {S::kSlicing, S::kFailed}},
      {S::kCancelled, {S::kCancelled}},
      {S::kInterrupted, {S::kSlicing, S::kReady, S::kPrinting, S::kInterrupted}},
  };
  return paths.at(state);
}

JobId JobIn(JobStore& store, JobState state) {
  const JobId id = SubmitJob(store, "part");
  for (JobState s : PathTo(state)) Walk(store, id, {s});
  return id;
}

TEST(JobState, NamesRoundTrip) {
  for (JobState s : kAllJobStates) EXPECT_EQ(ParseJobState(JobStateName(s)), s);
  EXPECT_FALSE(ParseJobState("running"));
}

TEST(JobState, OnlyDoneAndCancelledAreFinal) {
  for (JobState s : kAllJobStates) {
    EXPECT_EQ(IsFinal(s), s == JobState::kDone || s == JobState::kCancelled) << JobStateName(s);
  }
}

TEST(JobState, EveryLegalTransitionIsTakenWithItsEvent) {
  TempDir dir;
  TestClock clock;
  auto store = OpenStore(dir.path().string(), &clock);
  ASSERT_TRUE(store);
  for (const JobTransition& t : LegalTransitions()) {
    SCOPED_TRACE(fmt::format("{} -> {}", JobStateName(t.from), JobStateName(t.to)));
    const JobId id = JobIn(*store, t.from);
    clock.now_ms += 1000;
    ASSERT_TRUE(store->Transition(id, t.to, "", "operator").ok());
    Result<JobDetail> d = store->Show(id);
    ASSERT_TRUE(d);
    EXPECT_EQ(d->job.state, t.to);
    EXPECT_EQ(d->job.updated_unix_ms, clock.now_ms);
    const JobEvent& e = d->events.back();
    EXPECT_EQ(e.from, t.from);
    EXPECT_EQ(e.to, t.to);
    EXPECT_EQ(e.reason, t.meaning);
    EXPECT_EQ(e.actor, "operator");
    EXPECT_EQ(e.at_unix_ms, clock.now_ms);
    EXPECT_EQ(d->events.size(), PathTo(t.from).size() + 2);  // submission, path, this one
  }
}

TEST(JobState, IllegalTransitionsAreRefusedAndWriteNothing) {
  TempDir dir;
  TestClock clock;
  auto store = OpenStore(dir.path().string(), &clock);
  ASSERT_TRUE(store);
  using S = JobState;
  const std::pair<S, S> sample[] = {
      {S::kQueued, S::kPrinting}, {S::kQueued, S::kDone},       {S::kSlicing, S::kPrinting},
      {S::kReady, S::kDone},      {S::kPrinting, S::kReady},    {S::kPaused, S::kDone},
      {S::kDone, S::kPrinting},   {S::kDone, S::kQueued},       {S::kCancelled, S::kQueued},
      {S::kFailed, S::kPrinting}, {S::kInterrupted, S::kReady}, {S::kQueued, S::kQueued},
  };
  for (const auto& [from, to] : sample) {
    ASSERT_FALSE(IsLegalTransition(from, to));
    const JobId id = JobIn(*store, from);
    Result<JobDetail> before = store->Show(id);
    ASSERT_TRUE(before);
    clock.now_ms += 1000;
    Status s = store->Transition(id, to, "asked", "operator");
    EXPECT_EQ(s.code(), StatusCode::kFailedPrecondition);
    EXPECT_NE(s.message().find(fmt::format("job {} is {}: it cannot become {}", id,
                                           JobStateName(from), JobStateName(to))),
              std::string::npos)
        << s.message();
    Result<JobDetail> after = store->Show(id);
    ASSERT_TRUE(after);
    EXPECT_EQ(after->job.state, from);
    EXPECT_EQ(after->job.updated_unix_ms, before->job.updated_unix_ms);
    EXPECT_EQ(after->events.size(), before->events.size());
  }
  Status final_state = store->Transition(JobIn(*store, S::kDone), S::kQueued, "", "operator");
  EXPECT_NE(final_state.message().find("done is final"), std::string::npos)
      << final_state.message();
}

TEST(JobState, AnUnknownJobIsNotFound) {
  TempDir dir;
  TestClock clock;
  auto store = OpenStore(dir.path().string(), &clock);
  ASSERT_TRUE(store);
  Status s = store->Transition(42, JobState::kSlicing, "", "operator");
  EXPECT_EQ(s.code(), StatusCode::kNotFound);
  EXPECT_EQ(s.message(), "no job 42");
}

}  // namespace
}  // namespace fdm::jobstore
