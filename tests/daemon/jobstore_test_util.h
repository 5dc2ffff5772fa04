// Helpers of the job store tests: a store in a temp folder with a clock the test moves, a stored
// part and a job to submit.
#pragma once

#include <memory>
#include <string>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "fdm/jobstore/job_store.h"
#include "temp_dir.h"

namespace fdm::jobstore::testing {

using fdm::testing::Contents;
using fdm::testing::Names;
using fdm::testing::TempDir;

// A clock the test sets; starts at 2026-01-01T00:00:00Z.
struct TestClock {
  int64_t now_ms = 1'767'225'600'000;
};

// A store in `dir` with the clock `clock` (which must outlive it); a failed open fails the test
// and returns null.
std::unique_ptr<JobStore> OpenStore(const std::string& dir, TestClock* clock,
                                    JobStoreOptions options = {});

// A job of one stored part (bytes "solid <name>...") for `machine`; a failure fails the test.
NewJob OnePartJob(JobStore& store, const std::string& name, const std::string& machine = "m1");

// Submits OnePartJob and returns its id (0 and a failed test on error).
JobId SubmitJob(JobStore& store, const std::string& name, const std::string& machine = "m1",
                int priority = 0);

// Moves job `id` through each state of `path` in order; a refusal fails the test.
void Walk(JobStore& store, JobId id, std::initializer_list<JobState> path);

// count(*) of `table` through a separate connection (-1 and a failed test on error).
int64_t CountRows(const std::string& database, const std::string& table);

}  // namespace fdm::jobstore::testing
