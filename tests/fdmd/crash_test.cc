// fdmd as its users run it, killed: the fdmd executable serves a simulated FDM 1600 on a real pty
// and is killed with SIGKILL at random points of one build (while slicing, starting, streaming,
// shaking hands again) and started again each time, with a job submitted to its job store. The
// build must end done with every command of its program executed exactly once, in order, and
// the store must pass integrity_check after every kill.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <thread>

#include <fmt/format.h>

#include "executed_log.h"
#include "fdm/calibdb/defaults.h"
#include "fdm/hwlink/program_file.h"
#include "fdm/jobstore/job_store.h"
#include "fdm/mesh/mesh_generators.h"
#include "fdm/mesh/stl_writer.h"
#include "fdm/sim/serve.h"
#include "state_paths.h"
#include "value_or_fail.h"

extern char** environ;

namespace fdm::fdmd {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using hwlink::Command;
using jobstore::JobState;
using test_support::ExecutedLog;
using test_support::ValueOrFail;

// A running fdmd process, killed with SIGKILL when it goes out of scope.
class FdmdProcess {
 public:
  FdmdProcess(const std::string& config, const std::string& log) {
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    posix_spawn_file_actions_adddup2(&actions, 1, 2);
    std::string binary = FDMD_BINARY, flag = "--config", path = config;
    char* argv[] = {binary.data(), flag.data(), path.data(), nullptr};
    if (posix_spawn(&pid_, binary.c_str(), &actions, nullptr, argv, environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&actions);
  }
  ~FdmdProcess() { Kill(); }
  bool ok() const { return pid_ > 0; }
  pid_t pid() const { return pid_; }
  // SIGKILL, and the exit collected.
  void Kill() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGKILL);
    int status = 0;
    ::waitpid(pid_, &status, 0);
    pid_ = -1;
  }
  // SIGTERM; the exit status, or -1 when it did not stop within `timeout`.
  int Terminate(std::chrono::seconds timeout) {
    ::kill(pid_, SIGTERM);
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      int status = 0;
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      }
      std::this_thread::sleep_for(20ms);
    }
    return -1;
  }

 private:
  pid_t pid_ = -1;
};

std::string ReadAll(const fs::path& p) {
  std::ifstream in(p);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

class FdmdCrashTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           fmt::format("fdmd_crash_{}_{}", getpid(),
                       ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    sim::ServeOptions o;
    o.link.speed = std::numeric_limits<double>::infinity();
    o.link.underrun_after = 1s;
    o.link.baud = 57600;  // a slower line: the build lasts long enough for ten kills
    o.link_path = (dir_ / "link").string();
    sim_ =
        ValueOrFail(sim::Server::Start(o, [this](uint64_t i, const Command& c) { log_.Add(i, c); }),
                    "starting the simulator");
    config_ = (dir_ / "fdmd.conf").string();
    std::ofstream(config_) << fmt::format(
        R"({{"state_directory": "{}", "api": {{"socket": "{}"}},
            "queue": {{"require_plate_clear": false}},
            "machines": [{{"name": "m0", "device": "{}", "baud": 57600,
                           "profile": "{}", "envelope_mm": [254, 254, 254],
                           "link": {{"heartbeat_ms": 100, "link_timeout_ms": 1500,
                                     "reconnect_max_ms": 200}}}}]}})",
        (dir_ / "state").string(), (dir_ / "api.sock").string(), o.link_path,
        calibdb::kDefaultProfileName);
  }
  void TearDown() override {
    sim_.reset();
    if (!HasFailure()) fs::remove_all(dir_);
  }

  // Submits a block of `size_mm` to m0 through the job store, as the API would.
  jobstore::JobId SubmitBlock(mesh::Vec3 size_mm) {
    jobstore::JobStore store = OpenStore();
    const jobstore::StoredPart part =
        ValueOrFail(store.StorePart(mesh::StlBytes(mesh::MakeBlock({0, 0, 0}, size_mm))), "part");
    jobstore::NewJob job;
    job.name = "block";
    job.parts.push_back({"block.stl", part.hash, 0, std::nullopt});
    job.profile = calibdb::kDefaultProfileName;
    job.machine = "m0";
    return ValueOrFail(store.Submit(job, "test"), "submit");
  }

  jobstore::JobStore OpenStore() {
    return ValueOrFail(jobstore::JobStore::Open((dir_ / "state").string()), "opening the store");
  }

  fs::path dir_;
  std::string config_;
  ExecutedLog log_;
  std::unique_ptr<sim::Server> sim_;
};

TEST_F(FdmdCrashTest, KilledAtTenRandomPointsOfABuildItFinishesWithEveryCommandExecutedOnce) {
  const std::string log = (dir_ / "fdmd.log").string();
  const jobstore::JobId id = SubmitBlock({50, 50, 6});
  std::mt19937 random(20261216);
  std::uniform_int_distribution<int> delay_ms(0, 900);
  int kills = 0;
  std::vector<std::string> killed_in;
  const auto deadline = std::chrono::steady_clock::now() + 240s;
  for (;;) {
    ASSERT_LT(std::chrono::steady_clock::now(), deadline) << ReadAll(log);
    FdmdProcess fdmd(config_, log);
    ASSERT_TRUE(fdmd.ok());
    const bool kill = kills < 10;
    const auto until = std::chrono::steady_clock::now() +
                       (kill ? std::chrono::milliseconds(delay_ms(random)) : 120s);
    JobState state = JobState::kQueued;
    while (std::chrono::steady_clock::now() < until) {
      jobstore::JobStore store = OpenStore();
      state = ValueOrFail(store.Show(id), "show").job.state;
      if (state == JobState::kDone) break;
      std::this_thread::sleep_for(20ms);
    }
    if (state == JobState::kDone) break;
    ASSERT_TRUE(kill) << "the build did not finish after the last restart\n" << ReadAll(log);
    fdmd.Kill();
    ++kills;
    killed_in.emplace_back(jobstore::JobStateName(state));
    jobstore::JobStore store = OpenStore();
    ASSERT_EQ(ValueOrFail(store.IntegrityCheck(), "integrity check"), "ok")
        << "after kill " << kills;
  }
  EXPECT_EQ(kills, 10) << "the build finished before ten kills";
  std::string where;
  for (const std::string& s : killed_in) where += " " + s;
  RecordProperty("killed_in", where);
  std::cout << "killed while:" << where << "\n";

  const hwlink::ProgramFile program =
      ValueOrFail(hwlink::ReadProgramFile(ProgramPath((dir_ / "state").string(), id)), "program");
  const std::vector<Command> commands =
      ValueOrFail(hwlink::DecodeCommands(program.commands), "decode");
  const auto executed = log_.Get();
  ASSERT_EQ(executed.size(), commands.size()) << ReadAll(log);
  for (size_t i = 0; i < executed.size(); ++i) {
    ASSERT_EQ(executed[i].first, i) << "command " << i << " executed out of order or twice";
    ASSERT_EQ(executed[i].second, commands[i]) << "command " << i << " differs from the program";
  }
  jobstore::JobStore store = OpenStore();
  EXPECT_EQ(ValueOrFail(store.IntegrityCheck(), "integrity check"), "ok");
}

TEST_F(FdmdCrashTest, SigtermPausesTheBuildAtASafePointAndExitsCleanly) {
  const std::string log = (dir_ / "fdmd.log").string();
  const jobstore::JobId id = SubmitBlock({30, 30, 3});
  FdmdProcess fdmd(config_, log);
  ASSERT_TRUE(fdmd.ok());
  for (int i = 0; i < 1000; ++i) {
    jobstore::JobStore store = OpenStore();
    if (ValueOrFail(store.Show(id), "show").job.state == JobState::kPrinting) break;
    std::this_thread::sleep_for(20ms);
  }
  std::this_thread::sleep_for(500ms);
  EXPECT_EQ(fdmd.Terminate(30s), 0) << ReadAll(log);
  jobstore::JobStore store = OpenStore();
  const jobstore::JobDetail d = ValueOrFail(store.Show(id), "show");
  EXPECT_EQ(d.job.state, JobState::kPaused) << ReadAll(log);
  EXPECT_FALSE(fs::exists(dir_ / "api.sock")) << "the socket was left behind";
  // Paused at a z step: what the machine executed ends just before a Z_STEP.
  const hwlink::ProgramFile program =
      ValueOrFail(hwlink::ReadProgramFile(ProgramPath((dir_ / "state").string(), id)), "program");
  const std::vector<Command> commands =
      ValueOrFail(hwlink::DecodeCommands(program.commands), "decode");
  const size_t executed = log_.Get().size();
  ASSERT_LT(executed, commands.size());
  EXPECT_TRUE(std::holds_alternative<hwlink::ZStep>(commands[executed]));
  ASSERT_TRUE(d.job.checkpoint);
  EXPECT_EQ(d.job.checkpoint->command_index, executed);
}

TEST_F(FdmdCrashTest, SighupAppliesTheQueuePolicyAndKeepsTheRunningOneWhenTheFileIsBad) {
  const std::string log = (dir_ / "fdmd.log").string();
  FdmdProcess fdmd(config_, log);
  ASSERT_TRUE(fdmd.ok());
  const auto wait_for_log = [&](std::string_view text) {
    for (int i = 0; i < 250; ++i) {
      if (ReadAll(log).find(text) != std::string::npos) return true;
      std::this_thread::sleep_for(20ms);
    }
    ADD_FAILURE() << "fdmd's log lacks '" << text << "':\n" << ReadAll(log);
    return false;
  };
  ASSERT_TRUE(wait_for_log("serving on"));
  const std::string good = ReadAll(config_);
  std::string gated = good;
  gated.replace(gated.find("\"require_plate_clear\": false"), 28, "\"require_plate_clear\": true ");
  std::ofstream(config_) << gated;
  ::kill(fdmd.pid(), SIGHUP);
  ASSERT_TRUE(wait_for_log("reloaded: applied: the queue policy"));
  std::ofstream(config_) << "{\"state_directory\": 7}";
  ::kill(fdmd.pid(), SIGHUP);
  ASSERT_TRUE(wait_for_log("the configuration was not reloaded (the running one stays)"));
  // The gate reloaded is the one in force: a job waits for the plate.
  const jobstore::JobId id = SubmitBlock({8, 8, 2});
  jobstore::JobStore store = OpenStore();
  for (int i = 0; i < 500; ++i) {
    if (ValueOrFail(store.Show(id), "show").job.state == JobState::kReady) break;
    std::this_thread::sleep_for(20ms);
  }
  std::this_thread::sleep_for(1500ms);
  EXPECT_EQ(ValueOrFail(store.Show(id), "show").job.state, JobState::kReady) << ReadAll(log);
  ASSERT_TRUE(store.ConfirmPlateClear("m0", "test").ok());
  for (int i = 0; i < 1000; ++i) {
    if (ValueOrFail(store.Show(id), "show").job.state == JobState::kDone) break;
    std::this_thread::sleep_for(20ms);
  }
  EXPECT_EQ(ValueOrFail(store.Show(id), "show").job.state, JobState::kDone) << ReadAll(log);
  EXPECT_EQ(fdmd.Terminate(30s), 0);
}

}  // namespace
}  // namespace fdm::fdmd
