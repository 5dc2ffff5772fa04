// fdmd's API endpoints end to end: a real api::Server on a Unix socket, run by one thread of its
// own as fdmd runs it, serving fdm_routes over a job store of 1,000 jobs (submitted through the
// store, in every state, on three machines, the printing ones with 200 z steps of checkpoints),
// and the real ApiClient on one kept-alive connection. Each request's wall time is collected and
// the 50th and 99th percentiles are reported as counters (microseconds), with the response size.
// The target is under 10 ms at the 99th percentile for the list and the status.
//
//   build/bin/api_latency_bench --benchmark_counters_tabular=true
//
// Measured on the shared 2-core machine (RelWithDebInfo, other builds running), three runs at
// load averages 4.0, 6.6 and 5.4; wall time per request, p50 / p99 in milliseconds:
//
//   request                               p50              p99              response
//   GET /v1/jobs (a page of 100)          0.83 to 1.44     4.3 to 7.5       37.6 KB
//   GET /v1/jobs/{id} (random)            0.32 to 0.33     1.9 to 4.5       8.7 KB mean
//   GET /v1/status                        0.15 to 0.31     0.27 to 2.6      0.3 KB
//   GET /v1/machines (three)              0.08 to 0.16     0.12 to 3.6      0.9 KB
//
// The client's own CPU time is 0.3 to 0.4 ms per list request (parsing 37.6 KB); the tail is the
// wait for a core on the loaded machine: the quietest run's status p99 is 0.27 ms.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <optional>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <benchmark/benchmark.h>
#include <fmt/format.h>
#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/io_context.hpp>

#include "fdm/api/api_client.h"
#include "fdm/api/server.h"
#include "fdm/jobstore/job_store.h"
#include "fdm/routes/routes.h"

namespace {

using namespace fdm;
using jobstore::JobId;
using jobstore::JobState;

constexpr int kJobs = 1000;
constexpr int kMachines = 3;

// The daemon's side as far as the read endpoints ask: each machine's runner state.
class BenchControl : public routes::DaemonControl {
 public:
  void Wake() override {}
  Status Pause(routes::JobId, std::string_view) override { return Refused(); }
  Status Resume(routes::JobId, std::string_view) override { return Refused(); }
  Status Cancel(routes::JobId, std::string_view) override { return Refused(); }
  Result<routes::DriveResult> Drive(const std::string&, const routes::DriveRequest&) override {
    return Refused();
  }
  std::vector<routes::MachineState> Machines() override {
    std::vector<routes::MachineState> out;
    for (int m = 0; m < kMachines; ++m) {
      routes::MachineState s;
      s.name = fmt::format("m{}", m);
      s.device = fmt::format("/dev/ttyUSB{}", m);
      s.link = "connected";
      s.activity = "idle";
      s.link_stats = {{"frames_sent", 1e6}, {"retransmissions", 12}, {"rtt_ms", 4.2}};
      out.push_back(std::move(s));
    }
    return out;
  }
  std::optional<routes::JobProgress> Progress(routes::JobId) override { return std::nullopt; }

 private:
  static Status Refused() { return Status::FailedPrecondition("the benchmark changes no job"); }
};

// The state directory with its 1,000 jobs, the routes on a server on its own thread; removed at
// exit.
class BenchServer {
 public:
  BenchServer() : work_(boost::asio::make_work_guard(io_)) {
    if (Status s = Start(); !s.ok()) error_ = s.ToString();
  }
  ~BenchServer() {
    server_.reset();
    work_.reset();
    io_.stop();
    if (thread_.joinable()) thread_.join();
    store_.reset();
    std::error_code ec;
    if (!dir_.empty()) std::filesystem::remove_all(dir_, ec);
  }
  const std::string& error() const { return error_; }
  const std::string& socket() const { return config_.api.socket; }
  const std::vector<JobId>& ids() const { return ids_; }

 private:
  Status Start() {
    std::string pattern =
        (std::filesystem::temp_directory_path() / "api-latency-bench-XXXXXX").string();
    if (::mkdtemp(pattern.data()) == nullptr) return Status::IoError("mkdtemp failed");
    dir_ = pattern;
    config_.state_directory = dir_ + "/state";
    config_.api.socket = dir_ + "/api.sock";
    for (int m = 0; m < kMachines; ++m) {
      daemon::MachineConfig machine;
      machine.name = fmt::format("m{}", m);
      machine.device = fmt::format("/dev/ttyUSB{}", m);
      machine.profile = "p400-t12-270-70-raster";
      machine.envelope_mm = {406.4, 355.6, 406.4};
      config_.machines.push_back(machine);
    }
    FDM_RETURN_IF_ERROR(Fill());
    FDM_ASSIGN_OR_RETURN(jobstore::JobStore store,
                         jobstore::JobStore::Open(config_.state_directory));
    store_.emplace(std::move(store));
    topic_ = std::make_shared<api::EventTopic>();
    routes::RoutesContext context;
    context.store = &*store_;
    context.control = &control_;
    context.events = topic_;
    context.config = &config_;
    context.version = "bench";
    api::Router router;
    FDM_RETURN_IF_ERROR(routes::AddRoutes(router, std::move(context)));
    api::ServerOptions options;
    options.unix_socket.path = config_.api.socket;
    FDM_ASSIGN_OR_RETURN(server_, api::Server::Start(io_, std::move(router), options));
    thread_ = std::thread([this] { io_.run(); });
    return Status::Ok();
  }

  // 1,000 jobs through a set-up connection of its own (process-crash durability: quicker, and
  // the latency runs only read).
  Status Fill() {
    jobstore::JobStoreOptions fast;
    fast.durability = jobstore::Durability::kProcessCrash;
    FDM_ASSIGN_OR_RETURN(jobstore::JobStore store,
                         jobstore::JobStore::Open(config_.state_directory, fast));
    const std::vector<JobState> paths[] = {
        {JobState::kSlicing, JobState::kReady, JobState::kPrinting, JobState::kDone},
        {JobState::kSlicing, JobState::kReady, JobState::kPrinting, JobState::kPaused},
        {JobState::kSlicing, JobState::kReady, JobState::kCancelled},
        {JobState::kSlicing, JobState::kReady},
        {},
    };
    for (int i = 0; i < kJobs; ++i) {
      jobstore::NewJob job;
      job.name = fmt::format("job-{}", i);
      job.profile = "p400-t12-270-70-raster";
      job.machine = fmt::format("m{}", i % kMachines);
      job.priority = i % 7;
      for (int k = 0; k < 2; ++k) {
        FDM_ASSIGN_OR_RETURN(const jobstore::StoredPart part,
                             store.StorePart(fmt::format("solid part-{}-{}\nendsolid\n", i, k)));
        job.parts.push_back({fmt::format("part-{}.stl", k), part.hash, 0, std::nullopt});
      }
      FDM_ASSIGN_OR_RETURN(const JobId id, store.Submit(job, "bench"));
      for (JobState s : paths[i % std::size(paths)]) {
        FDM_RETURN_IF_ERROR(store.Transition(id, s, "", "bench"));
        for (uint32_t z = 0; s == JobState::kPrinting && z < 200; ++z) {
          FDM_RETURN_IF_ERROR(store.RecordCheckpoint(id, z * 50 + 49, z));
        }
      }
      ids_.push_back(id);
    }
    return Status::Ok();
  }

  boost::asio::io_context io_;
  std::optional<boost::asio::executor_work_guard<boost::asio::io_context::executor_type>> work_;
  std::string dir_;
  daemon::Config config_;
  BenchControl control_;
  std::optional<jobstore::JobStore> store_;
  std::shared_ptr<api::EventTopic> topic_;
  std::unique_ptr<api::Server> server_;
  std::thread thread_;
  std::vector<JobId> ids_;
  std::string error_;
};

BenchServer& Server() {
  static BenchServer server;
  return server;
}

// Sends GET `target()` once per iteration on one kept-alive connection and reports the 50th and
// 99th percentile of the wall time (p50_us, p99_us) and the mean response size.
template <typename Target>
void TimedGets(benchmark::State& state, Target target) {
  if (!Server().error().empty()) return state.SkipWithError(Server().error().c_str());
  api::ApiClient client = api::ApiClient::Unix(Server().socket());
  std::vector<double> us;
  double bytes = 0;
  for (auto _ : state) {
    const std::string t = target();
    const auto start = std::chrono::steady_clock::now();
    Result<api::ClientResponse> r = client.Get(t);
    const auto end = std::chrono::steady_clock::now();
    if (!r || r->status != 200) {
      return state.SkipWithError(r ? r->ErrorText().c_str() : r.error().ToString().c_str());
    }
    bytes += static_cast<double>(r->body.size());
    us.push_back(std::chrono::duration<double, std::micro>(end - start).count());
  }
  if (us.empty()) return;
  std::sort(us.begin(), us.end());
  state.counters["p50_us"] = us[us.size() / 2];
  state.counters["p99_us"] = us[std::min(us.size() - 1, us.size() * 99 / 100)];
  state.counters["response_bytes"] = bytes / static_cast<double>(us.size());
}

void BM_ListJobs(benchmark::State& state) {
  TimedGets(state, [] { return std::string("/v1/jobs"); });
}
BENCHMARK(BM_ListJobs)->Unit(benchmark::kMicrosecond)->UseRealTime()->MinTime(2.0);

// A job picked at random each time; a fifth of them printed, with 200 z steps of checkpoints.
void BM_ShowJob(benchmark::State& state) {
  std::mt19937 random(1);
  TimedGets(state, [&] {
    const std::vector<JobId>& ids = Server().ids();
    return fmt::format("/v1/jobs/{}", ids[random() % ids.size()]);
  });
}
BENCHMARK(BM_ShowJob)->Unit(benchmark::kMicrosecond)->UseRealTime()->MinTime(2.0);

void BM_Status(benchmark::State& state) {
  TimedGets(state, [] { return std::string("/v1/status"); });
}
BENCHMARK(BM_Status)->Unit(benchmark::kMicrosecond)->UseRealTime()->MinTime(2.0);

void BM_Machines(benchmark::State& state) {
  TimedGets(state, [] { return std::string("/v1/machines"); });
}
BENCHMARK(BM_Machines)->Unit(benchmark::kMicrosecond)->UseRealTime()->MinTime(2.0);

}  // namespace

BENCHMARK_MAIN();
