#include "jobstore_test_util.h"

#include <fmt/format.h>

#include "fdm/sqlite/sqlite.h"

namespace fdm::jobstore::testing {

std::unique_ptr<JobStore> OpenStore(const std::string& dir, TestClock* clock,
                                    JobStoreOptions options) {
  options.clock = [clock] { return clock->now_ms; };
  Result<JobStore> store = JobStore::Open(dir, options);
  if (!store) {
    ADD_FAILURE() << store.error().ToString();
    return nullptr;
  }
  return std::make_unique<JobStore>(std::move(*store));
}

NewJob OnePartJob(JobStore& store, const std::string& name, const std::string& machine) {
  NewJob job;
  job.name = name;
  job.profile = "p400-t12-270-70-raster";
  job.machine = machine;
  Result<StoredPart> part = store.StorePart(fmt::format("solid {}\nendsolid {}\n", name, name));
  if (!part) {
    ADD_FAILURE() << part.error().ToString();
    return job;
  }
  job.parts.push_back({name + ".stl", part->hash, part->bytes, std::nullopt});
  return job;
}

JobId SubmitJob(JobStore& store, const std::string& name, const std::string& machine,
                int priority) {
  NewJob job = OnePartJob(store, name, machine);
  job.priority = priority;
  Result<JobId> id = store.Submit(job, "test");
  if (!id) {
    ADD_FAILURE() << id.error().ToString();
    return 0;
  }
  return *id;
}

void Walk(JobStore& store, JobId id, std::initializer_list<JobState> path) {
  for (JobState to : path) {
    Status s = store.Transition(id, to, "", "test");
    if (!s.ok()) {
      ADD_FAILURE() << "to " << JobStateName(to) << ": " << s.ToString();
      return;
    }
  }
}

int64_t CountRows(const std::string& database, const std::string& table) {
  Result<sql::Connection> db = sql::Connection::Open(database, SQLITE_OPEN_READONLY);
  Result<int64_t> n = db ? db->QueryInt(fmt::format("SELECT count(*) FROM {}", table))
                         : Result<int64_t>(db.error());
  if (!n) {
    ADD_FAILURE() << "counting " << table << " in " << database << ": " << n.error().ToString();
    return -1;
  }
  return *n;
}

}  // namespace fdm::jobstore::testing
