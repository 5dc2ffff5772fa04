// The job store under the daemon's API load: list (a page of 100, and a filtered one) and show
// (one job with its parts, events and z-step checkpoints) with 1,000 jobs in the store, and
// checkpoint writes per second (each one a durable transaction: synchronous commits in WAL mode).
// The API's target is under 10 ms at the 99th percentile for list and status; each benchmark
// reports its p50 and p99 as counters (microseconds), of wall time and of CPU time.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <time.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "fdm/jobstore/job_store.h"

namespace {

using namespace fdm;
using namespace fdm::jobstore;

constexpr int kJobs = 1000;

// A state directory holding 1,000 jobs in every state, on three machines, with their events and
// (for the printing ones) 200 z steps of checkpoints; removed at exit.
class BenchStore {
 public:
  BenchStore() {
    std::string pattern =
        (std::filesystem::temp_directory_path() / "jobstore-bench-XXXXXX").string();
    dir_ = ::mkdtemp(pattern.data()) ? pattern : ".";
    // The set-up need not survive a power loss; BM_Checkpoint opens its own connection.
    JobStoreOptions fast;
    fast.durability = Durability::kProcessCrash;
    Result<JobStore> store = JobStore::Open(state(), fast);
    if (!store) return;
    store_ = std::make_unique<JobStore>(std::move(*store));
    const JobState paths[][4] = {
        {JobState::kSlicing, JobState::kReady, JobState::kPrinting, JobState::kDone},
        {JobState::kSlicing, JobState::kReady, JobState::kPrinting, JobState::kPaused},
        {JobState::kSlicing, JobState::kReady, JobState::kCancelled, JobState::kCancelled},
        {JobState::kSlicing, JobState::kReady, JobState::kReady, JobState::kReady},
    };
    for (int i = 0; i < kJobs; ++i) {
      NewJob job;
      job.name = fmt::format("job-{}", i);
      job.profile = "p400-t12-270-70-raster";
      job.machine = fmt::format("m{}", i % 3);
      job.priority = i % 7;
      for (int k = 0; k < 2; ++k) {
        Result<StoredPart> part =
            store_->StorePart(fmt::format("solid part-{}-{}\nendsolid\n", i, k));
        if (!part) return;
        job.parts.push_back({fmt::format("part-{}.stl", k), part->hash, 0, std::nullopt});
      }
      Result<JobId> id = store_->Submit(job, "bench");
      if (!id) return;
      const auto& path = paths[i % 4];
      for (size_t s = 0; s < 4; ++s) {
        if (s > 0 && path[s] == path[s - 1]) break;
        if (!store_->Transition(*id, path[s], "", "bench").ok()) return;
        if (path[s] == JobState::kPrinting) {
          for (uint32_t z = 0; z < 200; ++z) {
            if (!store_->RecordCheckpoint(*id, z * 50 + 49, z).ok()) return;
          }
        }
      }
      ids_.push_back(*id);
    }
    printing_ = store_
                    ->Submit(
                        [&] {
                          NewJob job;
                          job.name = "streaming";
                          job.profile = "p";
                          job.machine = "m9";
                          job.parts.push_back(
                              {"p.stl", store_->StorePart("solid s\nendsolid\n")->hash, 0, {}});
                          return job;
                        }(),
                        "bench")
                    .value();
    for (JobState s : {JobState::kSlicing, JobState::kReady, JobState::kPrinting}) {
      if (!store_->Transition(printing_, s, "", "bench").ok()) return;
    }
    ok_ = true;
  }
  ~BenchStore() {
    store_.reset();
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  bool ok() const { return ok_; }
  std::string state() const { return dir_ + "/state"; }
  JobStore& store() { return *store_; }
  const std::vector<JobId>& ids() const { return ids_; }
  JobId printing() const { return printing_; }

 private:
  std::string dir_;
  std::unique_ptr<JobStore> store_;
  std::vector<JobId> ids_;
  JobId printing_ = 0;
  bool ok_ = false;
};

BenchStore& Store() {
  static BenchStore store;
  return store;
}

// The calling thread's CPU time, in microseconds.
double ThreadCpuUs() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) * 1e6 + static_cast<double>(t.tv_nsec) / 1e3;
}

// The 50th and 99th percentiles of `us` as counters `name`_p50_us and `name`_p99_us.
void Percentiles(benchmark::State& state, std::vector<double>& us, const std::string& name) {
  std::sort(us.begin(), us.end());
  state.counters[name + "p50_us"] = us[us.size() / 2];
  state.counters[name + "p99_us"] = us[std::min(us.size() - 1, us.size() * 99 / 100)];
}

// Times each call of `op` and reports the 50th and 99th percentiles in microseconds, of the
// wall time (what a client waits, including waiting for a core on a shared machine) and of the
// thread's CPU time (what the store costs).
template <typename Op>
void Timed(benchmark::State& state, Op op) {
  std::vector<double> wall, cpu;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    const double cpu_start = ThreadCpuUs();
    if (!op()) {
      state.SkipWithError("the store refused the call");
      return;
    }
    cpu.push_back(ThreadCpuUs() - cpu_start);
    wall.push_back(
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start)
            .count());
  }
  if (wall.empty()) return;
  Percentiles(state, wall, "");
  Percentiles(state, cpu, "cpu_");
  state.SetItemsProcessed(static_cast<int64_t>(wall.size()));
}

void BM_ListPage(benchmark::State& state) {
  if (!Store().ok()) return state.SkipWithError("could not build the store");
  ListQuery q;
  q.limit = static_cast<size_t>(state.range(0));
  Timed(state, [&] {
    Result<ListPage> page = Store().store().List(q);
    benchmark::DoNotOptimize(page);
    return page.has_value() && page->jobs.size() == q.limit;
  });
}
BENCHMARK(BM_ListPage)->Arg(100)->Arg(1000)->Unit(benchmark::kMicrosecond);

void BM_ListFiltered(benchmark::State& state) {
  if (!Store().ok()) return state.SkipWithError("could not build the store");
  ListQuery q;
  q.states = {JobState::kReady, JobState::kPaused};
  q.machine = "m1";
  Timed(state, [&] {
    Result<ListPage> page = Store().store().List(q);
    benchmark::DoNotOptimize(page);
    return page.has_value() && !page->jobs.empty();
  });
}
BENCHMARK(BM_ListFiltered)->Unit(benchmark::kMicrosecond);

void BM_Show(benchmark::State& state) {
  if (!Store().ok()) return state.SkipWithError("could not build the store");
  std::mt19937 random(1);
  const std::vector<JobId>& ids = Store().ids();
  Timed(state, [&] {
    Result<JobDetail> d = Store().store().Show(ids[random() % ids.size()]);
    benchmark::DoNotOptimize(d);
    return d.has_value();
  });
}
BENCHMARK(BM_Show)->Unit(benchmark::kMicrosecond);

void BM_NextRunnable(benchmark::State& state) {
  if (!Store().ok()) return state.SkipWithError("could not build the store");
  Timed(state, [&] { return Store().store().Next("m0", false).has_value(); });
}
BENCHMARK(BM_NextRunnable)->Unit(benchmark::kMicrosecond);

// One checkpoint per call, as a machine's reports arrive, on a connection of its own with the
// durability of the argument (0: power loss, 1: process crash); items_per_second is the rate.
void BM_Checkpoint(benchmark::State& state) {
  if (!Store().ok()) return state.SkipWithError("could not build the store");
  JobStoreOptions options;
  options.durability = state.range(0) == 0 ? Durability::kPowerLoss : Durability::kProcessCrash;
  Result<JobStore> store = JobStore::Open(Store().state(), options);
  if (!store) return state.SkipWithError(store.error().ToString().c_str());
  uint64_t index = 0;
  Timed(state, [&] {
    ++index;
    return store->RecordCheckpoint(Store().printing(), index, static_cast<uint32_t>(index / 100))
        .ok();
  });
}
BENCHMARK(BM_Checkpoint)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
