// The daemon's tests' fixture: the real Daemon (slicing worker and machine runners) against
// simulated FDM 1600s served on real ptys (sim::Server) in this process, with jobs submitted to
// the real job store in a temporary state directory, and the helpers that wait for a job's state
// or the machine's progress (each fails the test when it times out).
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <functional>
#include <limits>
#include <thread>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "daemon.h"
#include "executed_log.h"
#include "fdm/calibdb/defaults.h"
#include "fdm/hwlink/program_file.h"
#include "fdm/mesh/mesh_generators.h"
#include "fdm/mesh/stl_writer.h"
#include "fdm/sim/serve.h"
#include "state_paths.h"
#include "value_or_fail.h"

namespace fdm::fdmd::daemon_test {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using hwlink::Command;
using jobstore::JobId;
using jobstore::JobState;
using test_support::ExecutedLog;
using test_support::ValueOrFail;

inline std::string TestName() {
  return ::testing::UnitTest::GetInstance()->current_test_info()->name();
}

struct SimMachine {
  ExecutedLog log;
  std::unique_ptr<sim::Server> server;
  nlohmann::json Control(const nlohmann::json& request) {
    return nlohmann::json::parse(server->Control(request.dump()));
  }
};

class DaemonTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / fmt::format("fdmd_{}_{}", getpid(), TestName());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    config_.file = (dir_ / "fdmd.conf").string();
    config_.state_directory = (dir_ / "state").string();
    config_.api.socket = (dir_ / "api.sock").string();
    config_.queue.require_plate_clear = false;
    options_.store.durability = jobstore::Durability::kProcessCrash;
    options_.slicing_threads = 1;
  }
  void TearDown() override {
    daemon_.reset();
    sims_.clear();
    fs::remove_all(dir_);
  }

  // A simulated machine named `name`, added to the configuration.
  SimMachine& AddMachine(const std::string& name,
                         const std::function<void(sim::ServeOptions&)>& adjust = {}) {
    sim::ServeOptions o;
    o.link.speed = std::numeric_limits<double>::infinity();
    o.link.underrun_after = 1s;
    o.link_path = (dir_ / ("link-" + name)).string();
    if (adjust) adjust(o);
    auto sim = std::make_unique<SimMachine>();
    SimMachine* raw = sim.get();
    raw->server = ValueOrFail(
        sim::Server::Start(o, [raw](uint64_t i, const Command& c) { raw->log.Add(i, c); }),
        "starting the simulator");
    daemon::MachineConfig m;
    m.name = name;
    m.device = raw->server->host_path();
    m.profile = calibdb::kDefaultProfileName;
    m.envelope_mm = {254.0, 254.0, 254.0};
    m.link.heartbeat = 100ms;
    m.link.link_timeout = 1500ms;
    config_.machines.push_back(m);
    sims_.push_back(std::move(sim));
    return *raw;
  }

  void StartDaemon() {
    topic_ = std::make_shared<api::EventTopic>(100000);
    daemon_ = ValueOrFail(Daemon::Start(config_, topic_, options_), "starting the daemon");
    store_.emplace(ValueOrFail(jobstore::JobStore::Open(config_.state_directory, options_.store),
                               "opening the store"));
  }

  // Submits a block of `size_mm` (x, y, z) to `machine`.
  JobId Submit(const std::string& machine, mesh::Vec3 size_mm, int priority = 0,
               std::optional<int64_t> not_before = std::nullopt) {
    const mesh::Mesh block = mesh::MakeBlock({0, 0, 0}, size_mm);
    const jobstore::StoredPart part =
        ValueOrFail(store_->StorePart(mesh::StlBytes(block)), "storing the part");
    jobstore::NewJob job;
    job.name = "block";
    job.parts.push_back({"block.stl", part.hash, 0, std::nullopt});
    job.profile = calibdb::kDefaultProfileName;
    job.machine = machine;
    job.priority = priority;
    job.not_before_unix_ms = not_before;
    const JobId id = ValueOrFail(store_->Submit(job, "test"), "submitting");
    daemon_->Wake();
    return id;
  }

  // Submits a 40 x 40 x 4 mm block, long enough to act on while it prints, and waits until it
  // prints; 0 (and a failed test) when it does not.
  JobId PrintingBlock(const std::string& machine) {
    const JobId id = Submit(machine, {40, 40, 4});
    return WaitFor(id, JobState::kPrinting) ? id : 0;
  }

  JobState StateOf(JobId id) { return ValueOrFail(store_->Show(id), "show").job.state; }

  // Waits until job `id` is in `state`; fails the test with the job's events otherwise.
  bool WaitFor(JobId id, JobState state, std::chrono::seconds timeout = 60s) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      if (StateOf(id) == state) return true;
      std::this_thread::sleep_for(20ms);
    }
    std::string events;
    for (const jobstore::JobEvent& e : ValueOrFail(store_->Show(id), "show").events) {
      events += fmt::format("\n  -> {}: {}", jobstore::JobStateName(e.to), e.reason);
    }
    ADD_FAILURE() << "job " << id << " did not become " << jobstore::JobStateName(state)
                  << "; its events:" << events;
    return false;
  }

  std::vector<Command> ProgramOf(JobId id) {
    const hwlink::ProgramFile program = ValueOrFail(
        hwlink::ReadProgramFile(ProgramPath(config_.state_directory, id)), "reading the program");
    return ValueOrFail(hwlink::DecodeCommands(program.commands), "decoding the program");
  }

  std::string Reasons(JobId id) {
    std::string out;
    for (const jobstore::JobEvent& e : ValueOrFail(store_->Show(id), "show").events) {
      out += fmt::format("{}: {}\n", jobstore::JobStateName(e.to), e.reason);
    }
    return out;
  }

  fs::path dir_;
  daemon::Config config_;
  DaemonOptions options_;
  std::vector<std::unique_ptr<SimMachine>> sims_;
  std::shared_ptr<api::EventTopic> topic_;
  std::unique_ptr<Daemon> daemon_;
  std::optional<jobstore::JobStore> store_;
};

// Every command of `program` executed once, in order, from the machine's index `first` on.
inline void ExpectExecutedOnceInOrder(const std::vector<std::pair<uint64_t, Command>>& log,
                                      const std::vector<Command>& program, uint64_t first = 0) {
  ASSERT_EQ(log.size(), program.size());
  for (size_t i = 0; i < log.size(); ++i) {
    ASSERT_EQ(log[i].first, first + i) << "command " << i << " executed out of order";
    ASSERT_EQ(log[i].second, program[i]) << "command " << i << " differs from the program";
  }
}

// Waits until the machine executed everything below `index`.
inline bool WaitExecuted(Daemon& d, uint64_t index) {
  for (int i = 0; i < 500; ++i) {
    const auto machines = d.Machines();
    if (!machines.empty() && machines[0].exec_next >= index) return true;
    std::this_thread::sleep_for(20ms);
  }
  ADD_FAILURE() << "the machine did not execute up to " << index;
  return false;
}

}  // namespace fdm::fdmd::daemon_test
