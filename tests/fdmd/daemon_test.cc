// The daemon's work end to end, in one process: the real Daemon (slicing worker and machine
// runners) against simulated FDM 1600s served on real ptys (sim::Server), with the jobs
// submitted to the real job store in a temporary state directory. What the simulator executed
// is compared with the program fdmd sliced, command by command.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <mutex>
#include <set>
#include <thread>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "daemon.h"
#include "daemon_fixture.h"
#include "executed_log.h"
#include "fdm/calibdb/defaults.h"
#include "fdm/hwlink/program_file.h"
#include "fdm/mesh/mesh_generators.h"
#include "fdm/mesh/stl_writer.h"
#include "fdm/sim/serve.h"
#include "state_paths.h"
#include "stream_plan.h"
#include "value_or_fail.h"

namespace fdm::fdmd {
namespace {

using namespace daemon_test;

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using hwlink::Command;
using jobstore::JobId;
using jobstore::JobState;
using test_support::ValueOrFail;

TEST_F(DaemonTest, AJobGoesFromSubmissionToDoneAndTheMachineExecutedItsProgramExactly) {
  SimMachine& sim = AddMachine("m0");
  StartDaemon();
  const JobId id = Submit("m0", {12, 12, 3});
  ASSERT_TRUE(WaitFor(id, JobState::kDone)) << Reasons(id);
  ExpectExecutedOnceInOrder(sim.log.Get(), ProgramOf(id));
  EXPECT_GT(daemon_->EstimatedBuildSeconds(id).value_or(0.0), 60.0);  // heating alone
  const jobstore::JobDetail detail = ValueOrFail(store_->Show(id), "show");
  ASSERT_TRUE(detail.job.checkpoint);
  EXPECT_EQ(detail.job.checkpoint->command_index, ProgramOf(id).size());
  // A checkpoint for every z step of the program.
  const hwlink::ProgramFile program = ValueOrFail(
      hwlink::ReadProgramFile(ProgramPath(config_.state_directory, id)), "reading the program");
  EXPECT_EQ(detail.steps.size(), program.layers.size());
  std::vector<std::string> states;
  for (const jobstore::JobEvent& e : detail.events) states.emplace_back(JobStateName(e.to));
  EXPECT_EQ(states, (std::vector<std::string>{"queued", "slicing", "ready", "printing", "done"}));
  EXPECT_EQ(ValueOrFail(store_->IntegrityCheck(), "integrity"), "ok");
}

TEST_F(DaemonTest, SlicingEventsComeAtMostFourTimesASecondAndProgressTwice) {
  AddMachine("m0");
  StartDaemon();
  std::mutex mu;
  std::vector<std::chrono::steady_clock::time_point> arrived;  // one per event, in order
  const auto subscription = topic_->Subscribe([&] {
    std::lock_guard lock(mu);
    arrived.push_back(std::chrono::steady_clock::now());
  });
  // A part of many facets, so slicing it takes long enough to report several times.
  const jobstore::StoredPart part = ValueOrFail(
      store_->StorePart(mesh::StlBytes(mesh::MakeSphere({10, 10, 8}, 8, 60000))), "storing");
  jobstore::NewJob job;
  job.name = "sphere";
  job.parts.push_back({"sphere.stl", part.hash, 0, std::nullopt});
  job.profile = calibdb::kDefaultProfileName;
  job.machine = "m0";
  const JobId id = ValueOrFail(store_->Submit(job, "test"), "submitting");
  daemon_->Wake();
  ASSERT_TRUE(WaitFor(id, JobState::kDone, 240s)) << Reasons(id);
  const std::vector<api::Event> events = subscription->Take();
  ASSERT_FALSE(subscription->overflowed());
  std::lock_guard lock(mu);
  ASSERT_EQ(events.size(), arrived.size());
  // The time since the previous event of the same kind, for each event of that kind that
  // `counts` (a stage's end and the build's end are always reported).
  const auto gaps = [&](std::string_view type,
                        const std::function<bool(const nlohmann::json&)>& counts) {
    std::vector<double> out;
    std::optional<std::chrono::steady_clock::time_point> last;
    for (size_t i = 0; i < events.size(); ++i) {
      if (events[i].type != type) continue;
      if (last && counts(nlohmann::json::parse(events[i].data))) {
        out.push_back(std::chrono::duration<double>(arrived[i] - *last).count());
      }
      last = arrived[i];
    }
    return out;
  };
  const std::vector<double> slicing =
      gaps("slicing", [](const nlohmann::json& d) { return d.value("fraction", 1.0) < 1.0; });
  const std::vector<double> progress = gaps("progress", [](const nlohmann::json& d) {
    return d.value("commands_executed", 0) < d.value("commands_total", 0);
  });
  for (double g : slicing) EXPECT_GE(g, 0.24) << "slicing events " << g << " s apart";
  // However quick the slicing, its events are its stages' ends and four a second besides (the
  // pipeline reports every layer of every stage, hundreds of times here).
  std::vector<std::chrono::steady_clock::time_point> sliced;
  std::set<std::string> stages;
  for (size_t i = 0; i < events.size(); ++i) {
    if (events[i].type != "slicing") continue;
    sliced.push_back(arrived[i]);
    stages.insert(nlohmann::json::parse(events[i].data).value("stage", ""));
  }
  ASSERT_FALSE(sliced.empty());
  const double slicing_s = std::chrono::duration<double>(sliced.back() - sliced.front()).count();
  EXPECT_LE(sliced.size(), 2 * stages.size() + 1 + static_cast<size_t>(4 * slicing_s))
      << sliced.size() << " slicing events in " << slicing_s << " s, " << stages.size()
      << " stages";
  ASSERT_GE(progress.size(), 1u);
  for (double g : progress) EXPECT_GE(g, 0.49) << "progress events " << g << " s apart";
}

TEST_F(DaemonTest, TheEstimateIsReadAgainWhenTheJobsProgramIsRewritten) {
  AddMachine("m0");
  StartDaemon();
  const JobId id = Submit("m0", {8, 8, 2});
  ASSERT_TRUE(WaitFor(id, JobState::kDone)) << Reasons(id);
  const double first = daemon_->EstimatedBuildSeconds(id).value_or(0.0);
  ASSERT_GT(first, 0.0);
  const std::string path = ProgramPath(config_.state_directory, id);
  hwlink::ProgramFile program = ValueOrFail(hwlink::ReadProgramFile(path), "reading the program");
  program.header.totals.estimated_ms *= 3;
  const std::vector<uint8_t> bytes = ValueOrFail(hwlink::EncodeProgramFile(program), "encoding");
  std::ofstream(path, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(bytes.data()), static_cast<long>(bytes.size()));
  fs::last_write_time(path, fs::last_write_time(path) + 2s);
  EXPECT_NEAR(daemon_->EstimatedBuildSeconds(id).value_or(0.0), 3 * first, 0.01);
  fs::remove(path);
  EXPECT_FALSE(daemon_->EstimatedBuildSeconds(id).has_value());
}

TEST_F(DaemonTest, PauseStopsAtAZStepAndResumeFinishesTheBuildExactlyOnce) {
  SimMachine& sim = AddMachine("m0");
  StartDaemon();
  const JobId id = PrintingBlock("m0");
  ASSERT_NE(id, 0);
  std::this_thread::sleep_for(300ms);
  ASSERT_TRUE(daemon_->Pause(id, "test").ok());
  ASSERT_TRUE(WaitFor(id, JobState::kPaused)) << Reasons(id);
  // Paused at a safe point: the machine executed everything up to a Z_STEP, and nothing more.
  const auto at_pause = sim.log.Get();
  ASSERT_FALSE(at_pause.empty());
  const std::vector<Command> program = ProgramOf(id);
  ASSERT_LT(at_pause.size(), program.size()) << "the build finished before the pause";
  EXPECT_TRUE(std::holds_alternative<hwlink::ZStep>(program[at_pause.size()]))
      << "paused before command " << at_pause.size() << ", not a Z_STEP";
  std::this_thread::sleep_for(300ms);
  EXPECT_EQ(sim.log.Get().size(), at_pause.size()) << "the machine went on while paused";
  ASSERT_TRUE(daemon_->Resume(id, "test").ok());
  ASSERT_TRUE(WaitFor(id, JobState::kDone)) << Reasons(id);
  ExpectExecutedOnceInOrder(sim.log.Get(), program);
}

TEST_F(DaemonTest, CancelAbortsTheBuildOnTheMachine) {
  SimMachine& sim = AddMachine("m0");
  StartDaemon();
  const JobId id = PrintingBlock("m0");
  ASSERT_NE(id, 0);
  std::this_thread::sleep_for(300ms);
  ASSERT_TRUE(daemon_->Cancel(id, "test").ok());
  ASSERT_TRUE(WaitFor(id, JobState::kCancelled)) << Reasons(id);
  const size_t executed = sim.log.Get().size();
  EXPECT_LT(executed, ProgramOf(id).size());
  std::this_thread::sleep_for(300ms);
  EXPECT_EQ(sim.log.Get().size(), executed) << "the machine went on after the abort";
  // The machine is free for the next job, which is built whole.
  const JobId next = Submit("m0", {8, 8, 2});
  ASSERT_TRUE(WaitFor(next, JobState::kDone)) << Reasons(next);
}

TEST_F(DaemonTest, TwoMachinesBuildAtOnce) {
  SimMachine& a = AddMachine("a");
  SimMachine& b = AddMachine("b");
  StartDaemon();
  const JobId ja = Submit("a", {14, 14, 3});
  const JobId jb = Submit("b", {10, 16, 3});
  ASSERT_TRUE(WaitFor(ja, JobState::kDone)) << Reasons(ja);
  ASSERT_TRUE(WaitFor(jb, JobState::kDone)) << Reasons(jb);
  ExpectExecutedOnceInOrder(a.log.Get(), ProgramOf(ja));
  ExpectExecutedOnceInOrder(b.log.Get(), ProgramOf(jb));
}

TEST_F(DaemonTest, TheNextJobWaitsUntilThePlateIsConfirmedClear) {
  config_.queue.require_plate_clear = true;
  AddMachine("m0");
  StartDaemon();
  ASSERT_TRUE(store_->ConfirmPlateClear("m0", "test").ok());
  const JobId first = Submit("m0", {8, 8, 2});
  ASSERT_TRUE(WaitFor(first, JobState::kDone)) << Reasons(first);
  const JobId second = Submit("m0", {8, 8, 2});
  ASSERT_TRUE(WaitFor(second, JobState::kReady));
  std::this_thread::sleep_for(1500ms);  // more than the runner's poll interval
  EXPECT_EQ(StateOf(second), JobState::kReady) << "started with the last part on the plate";
  const auto machines = daemon_->Machines();
  ASSERT_EQ(machines.size(), 1u);
  EXPECT_EQ(machines[0].activity, "waiting for the plate to be confirmed clear");
  ASSERT_TRUE(store_->ConfirmPlateClear("m0", "operator").ok());
  daemon_->Wake();
  ASSERT_TRUE(WaitFor(second, JobState::kDone)) << Reasons(second);
}

TEST_F(DaemonTest, AScheduledJobWaitsForItsStartTime) {
  AddMachine("m0");
  StartDaemon();
  const int64_t now_ms = std::chrono::duration_cast<std::chrono::milliseconds>(
                             std::chrono::system_clock::now().time_since_epoch())
                             .count();
  const JobId id = Submit("m0", {8, 8, 2}, 0, now_ms + 2500);
  ASSERT_TRUE(WaitFor(id, JobState::kReady));
  std::this_thread::sleep_for(1000ms);
  EXPECT_EQ(StateOf(id), JobState::kReady) << "started before its time";
  ASSERT_TRUE(WaitFor(id, JobState::kDone)) << Reasons(id);
  const jobstore::JobDetail d = ValueOrFail(store_->Show(id), "show");
  for (const jobstore::JobEvent& e : d.events) {
    if (e.to == JobState::kPrinting) {
      EXPECT_GE(e.at_unix_ms, now_ms + 2500);
    }
  }
}

TEST_F(DaemonTest, PowerLossInterruptsTheJobAndResumeRebuildsFromTheFirstIncompleteStep) {
  SimMachine& sim = AddMachine("m0");
  StartDaemon();
  const JobId id = PrintingBlock("m0");
  ASSERT_NE(id, 0);
  std::this_thread::sleep_for(500ms);
  ASSERT_EQ(sim.Control({{"op", "fault"}, {"kind", "power-loss"}, {"lasts_ms", 200}})["ok"], true);
  ASSERT_TRUE(WaitFor(id, JobState::kInterrupted)) << Reasons(id);
  const jobstore::JobDetail d = ValueOrFail(store_->Show(id), "show");
  ASSERT_TRUE(d.job.checkpoint);
  const hwlink::ProgramFile program = ValueOrFail(
      hwlink::ReadProgramFile(ProgramPath(config_.state_directory, id)), "reading the program");
  const size_t step = FirstIncompleteStep(program, d.job.checkpoint->command_index);
  ASSERT_LT(step, program.layers.size());
  const size_t before = sim.log.Get().size();
  // The machine is back and shakes hands afresh; the operator resumes.
  Status resumed = Status::Unavailable("not yet");
  for (int i = 0; i < 100 && !resumed.ok(); ++i) {
    std::this_thread::sleep_for(50ms);
    resumed = daemon_->Resume(id, "test");
  }
  ASSERT_TRUE(resumed.ok()) << resumed.ToString();
  ASSERT_TRUE(WaitFor(id, JobState::kDone)) << Reasons(id);
  // After the loss: the preamble (homing, heating), then the program from that step on.
  const std::vector<Command> all = ProgramOf(id);
  const uint64_t preamble = program.layers.front().command;
  std::vector<Command> expected(all.begin(), all.begin() + preamble);
  expected.insert(expected.end(), all.begin() + program.layers[step].command, all.end());
  const auto log = sim.log.Get();
  ASSERT_GE(log.size(), before);
  std::vector<std::pair<uint64_t, Command>> after(log.begin() + before, log.end());
  ASSERT_FALSE(after.empty());
  ExpectExecutedOnceInOrder(after, expected, after.front().first);
}

TEST_F(DaemonTest, ShutdownPausesTheBuildAndTheNextDaemonResumesItWhereItPaused) {
  SimMachine& sim = AddMachine("m0");
  StartDaemon();
  const JobId id = PrintingBlock("m0");
  ASSERT_NE(id, 0);
  std::this_thread::sleep_for(300ms);
  EXPECT_TRUE(daemon_->Shutdown(10s));
  daemon_.reset();
  ASSERT_EQ(StateOf(id), JobState::kPaused) << Reasons(id);
  const std::vector<Command> program = ProgramOf(id);
  ASSERT_LT(sim.log.Get().size(), program.size()) << "the build finished before the shutdown";
  StartDaemon();
  Status resumed = Status::Unavailable("not yet");
  for (int i = 0; i < 100 && !resumed.ok(); ++i) {
    std::this_thread::sleep_for(50ms);
    resumed = daemon_->Resume(id, "test");
  }
  ASSERT_TRUE(resumed.ok()) << resumed.ToString();
  ASSERT_TRUE(WaitFor(id, JobState::kDone)) << Reasons(id);
  ExpectExecutedOnceInOrder(sim.log.Get(), program);
}

TEST_F(DaemonTest, ADaemonThatEndsMidBuildIsFollowedByOneThatResumesFromTheMachinesAccount) {
  SimMachine& sim = AddMachine("m0");
  StartDaemon();
  const JobId id = PrintingBlock("m0");
  ASSERT_NE(id, 0);
  std::this_thread::sleep_for(400ms);
  daemon_.reset();  // no pause: the store still says printing, the machine holds commands
  const std::vector<Command> program = ProgramOf(id);
  ASSERT_LT(sim.log.Get().size(), program.size()) << "the build finished before the end";
  StartDaemon();
  ASSERT_TRUE(WaitFor(id, JobState::kDone)) << Reasons(id);
  ExpectExecutedOnceInOrder(sim.log.Get(), program);
  std::vector<std::string> states;
  for (const jobstore::JobEvent& e : ValueOrFail(store_->Show(id), "show").events) {
    states.emplace_back(JobStateName(e.to));
  }
  EXPECT_EQ(states, (std::vector<std::string>{"queued", "slicing", "ready", "printing",
                                              "interrupted", "printing", "done"}));
}

TEST_F(DaemonTest, ADisconnectAndLineNoiseDuringABuildLoseNothingAndRepeatNothing) {
  SimMachine& sim = AddMachine("m0");
  StartDaemon();
  const JobId id = PrintingBlock("m0");
  ASSERT_NE(id, 0);
  ASSERT_EQ(
      sim.Control(
          {{"op", "noise"}, {"bit_error_rate_per_bit", 2e-5}, {"drop_rate_per_byte", 1e-4}})["ok"],
      true);
  std::this_thread::sleep_for(300ms);
  ASSERT_EQ(sim.Control({{"op", "fault"}, {"kind", "disconnect"}, {"lasts_ms", 300}})["ok"], true);
  ASSERT_TRUE(WaitFor(id, JobState::kDone)) << Reasons(id);
  ExpectExecutedOnceInOrder(sim.log.Get(), ProgramOf(id));
  const auto machines = daemon_->Machines();
  ASSERT_EQ(machines.size(), 1u);
  double handshakes = 0, repaired = 0;
  std::string stats;
  for (const auto& [name, value] : machines[0].link_stats) {
    if (name == "handshakes") handshakes = value;
    if (name == "crc_errors" || name == "naks_rx" || name == "retransmitted_frames") {
      repaired += value;
    }
    stats += fmt::format(" {}={}", name, value);
  }
  EXPECT_GE(handshakes, 2) << "the link did not reconnect:" << stats;
  EXPECT_GT(repaired, 0) << "no noise reached the link:" << stats;
}

TEST_F(DaemonTest, AFilamentOutPausesTheJobAndResumeCarriesOn) {
  SimMachine& sim = AddMachine("m0");
  StartDaemon();
  const JobId id = PrintingBlock("m0");
  ASSERT_NE(id, 0);
  std::this_thread::sleep_for(200ms);
  ASSERT_EQ(sim.Control({{"op", "fault"}, {"kind", "filament-out"}, {"after_mm3", 0}})["ok"], true);
  ASSERT_TRUE(WaitFor(id, JobState::kPaused)) << Reasons(id);
  EXPECT_NE(Reasons(id).find("filament"), std::string::npos) << Reasons(id);
  ASSERT_EQ(sim.Control({{"op", "clear"}, {"kind", "filament"}})["ok"], true);
  ASSERT_TRUE(daemon_->Resume(id, "test").ok());
  ASSERT_TRUE(WaitFor(id, JobState::kDone)) << Reasons(id);
  ExpectExecutedOnceInOrder(sim.log.Get(), ProgramOf(id));
}

TEST_F(DaemonTest, DriveHomesJogsHeatsAndLaysATestRoad) {
  SimMachine& sim = AddMachine("m0");
  StartDaemon();
  using Op = routes::DriveRequest::Op;
  routes::DriveRequest jog;
  jog.op = Op::kJog;
  jog.dx_mm = 10;
  // Before homing the head's position is not known.
  Result<routes::DriveResult> refused = Status::Unavailable("not connected yet");
  for (int i = 0; i < 100 && !refused && refused.error().code() == StatusCode::kUnavailable; ++i) {
    std::this_thread::sleep_for(50ms);
    refused = daemon_->Drive("m0", jog);
  }
  ASSERT_FALSE(refused);
  EXPECT_EQ(refused.error().code(), StatusCode::kInvalidArgument) << refused.error().ToString();
  EXPECT_NE(refused.error().message().find("home"), std::string::npos);

  routes::DriveRequest home;
  home.op = Op::kHome;
  ValueOrFail(daemon_->Drive("m0", home), "home");
  jog.dx_mm = 10;
  jog.dy_mm = 5;
  jog.dz_mm = 0.254;
  ValueOrFail(daemon_->Drive("m0", jog), "jog");
  routes::DriveRequest heat;
  heat.op = Op::kTemperature;
  heat.target_c = 270;
  heat.wait = true;
  ValueOrFail(daemon_->Drive("m0", heat), "heat");
  routes::DriveRequest road;
  road.op = Op::kExtrude;
  road.length_mm = 15;
  const routes::DriveResult last = ValueOrFail(daemon_->Drive("m0", road), "extrude");
  ASSERT_TRUE(WaitExecuted(*daemon_, last.end_index));
  const auto log = sim.log.Get();
  ASSERT_EQ(log.size(), 5u);
  EXPECT_EQ(log[0].second, Command(hwlink::Home{7}));
  EXPECT_EQ(log[1].second, Command(hwlink::ZStep{254, 254}));
  EXPECT_EQ(log[2].second, Command(hwlink::Travel{{10000, 5000}, 200}));
  EXPECT_EQ(log[3].second, Command(hwlink::SetTemperature{hwlink::Heater::kLiquefier, 2700, true}));
  const auto* r = std::get_if<hwlink::Road>(&log[4].second);
  ASSERT_NE(r, nullptr);
  EXPECT_EQ(r->points, (std::vector<hwlink::PointUm>{{25000, 5000}}));
  EXPECT_EQ(r->width_um, 500);

  // Out of the envelope: refused, nothing sent.
  jog.dx_mm = 1000;
  jog.dz_mm = 0;
  Result<routes::DriveResult> outside = daemon_->Drive("m0", jog);
  ASSERT_FALSE(outside);
  EXPECT_NE(outside.error().message().find("envelope"), std::string::npos);
  EXPECT_FALSE(daemon_->Drive("nope", home));
}

TEST_F(DaemonTest, DriveIsRefusedDuringAJobAndTheEmergencyStopInterruptsIt) {
  SimMachine& sim = AddMachine("m0");
  StartDaemon();
  const JobId id = PrintingBlock("m0");
  ASSERT_NE(id, 0);
  routes::DriveRequest home;
  home.op = routes::DriveRequest::Op::kHome;
  Result<routes::DriveResult> busy = daemon_->Drive("m0", home);
  ASSERT_FALSE(busy);
  EXPECT_EQ(busy.error().code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(busy.error().message().find("job " + std::to_string(id)), std::string::npos);
  std::this_thread::sleep_for(200ms);
  routes::DriveRequest stop;
  stop.op = routes::DriveRequest::Op::kEmergencyStop;
  ValueOrFail(daemon_->Drive("m0", stop), "emergency stop");
  ASSERT_TRUE(WaitFor(id, JobState::kInterrupted)) << Reasons(id);
  std::this_thread::sleep_for(200ms);
  const size_t executed = sim.log.Get().size();
  std::this_thread::sleep_for(300ms);
  EXPECT_EQ(sim.log.Get().size(), executed) << "the machine went on after the emergency stop";
  EXPECT_LT(executed, ProgramOf(id).size());
}

TEST_F(DaemonTest, DriveRunsARangeOfAProgramsZSteps) {
  SimMachine& sim = AddMachine("m0");
  StartDaemon();
  const JobId id = Submit("m0", {10, 10, 3});
  ASSERT_TRUE(WaitFor(id, JobState::kDone)) << Reasons(id);
  const std::vector<Command> all = ProgramOf(id);
  const size_t before = sim.log.Get().size();
  const hwlink::ProgramFile program = ValueOrFail(
      hwlink::ReadProgramFile(ProgramPath(config_.state_directory, id)), "reading the program");
  ASSERT_GE(program.layers.size(), 3u);
  routes::DriveRequest run;
  run.op = routes::DriveRequest::Op::kProgram;
  run.program_path = ProgramPath(config_.state_directory, id);
  run.from_step = 2;
  run.to_step = 3;
  const routes::DriveResult r = ValueOrFail(daemon_->Drive("m0", run), "program");
  ASSERT_TRUE(WaitExecuted(*daemon_, r.end_index));
  std::vector<Command> expected(all.begin(), all.begin() + program.layers[0].command);
  const uint64_t end = program.layers.size() > 3 ? program.layers[3].command : all.size();
  expected.insert(expected.end(), all.begin() + program.layers[1].command, all.begin() + end);
  const auto log = sim.log.Get();
  std::vector<std::pair<uint64_t, Command>> ran(log.begin() + before, log.end());
  ExpectExecutedOnceInOrder(ran, expected, r.first_index);
  run.to_step = 99999;
  EXPECT_FALSE(daemon_->Drive("m0", run));
}

size_t ThreadsOfThisProcess() {
  size_t n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator("/proc/self/task")) ++n;
  return n;
}

TEST_F(DaemonTest, EveryMachinesLinkRunsOnTheDaemonsOneLinkThread) {
  AddMachine("a");
  AddMachine("b");
  AddMachine("c");
  const size_t before = ThreadsOfThisProcess();
  StartDaemon();
  for (int i = 0; i < 200; ++i) {
    bool all = true;
    for (const auto& m : daemon_->Machines()) all = all && m.link == "connected";
    if (all) break;
    std::this_thread::sleep_for(20ms);
  }
  for (const auto& m : daemon_->Machines()) ASSERT_EQ(m.link, "connected") << m.name;
  std::this_thread::sleep_for(100ms);  // the threads that opened the devices have ended
  // The slicing worker and the one thread of the links, however many machines.
  EXPECT_EQ(ThreadsOfThisProcess() - before, 2u);
}

}  // namespace
}  // namespace fdm::fdmd
