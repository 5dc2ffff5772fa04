// fdm-sim serve's library over real ptys: the Server (pty, ServeEndpoint, SerialTransport) on
// one side and the project's HostSession on a SerialTransport on the pty's slave, as fdmd would
// drive a machine. Programs are small and run at --speed max, paced at 250000 baud.
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <fmt/format.h>

#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <thread>

#include "executed_log.h"
#include "fdm/hwlink/host_session.h"
#include "fdm/hwlink/serial_transport.h"
#include "fdm/sim/control_socket.h"
#include "fdm/sim/machine.h"
#include "fdm/sim/serve.h"
#include "serve_test_host.h"

namespace fdm::sim {
namespace {

using namespace std::chrono_literals;
using hwlink::Command;
using hwlink::HostEvent;
using testing::Host;
using testing::MakeProgram;
namespace fs = std::filesystem;

// The report of a Machine that executes `program` by itself: the simulated time it takes.
double OwnTotalSeconds(const std::vector<Command>& program) {
  Machine m(MachineModel::Fdm1600());
  for (const Command& c : program) EXPECT_EQ(m.Execute(c).fault, hwlink::FaultCode::kNone);
  return m.now_s();
}

std::string TempPath(const std::string& name) {
  return (fs::temp_directory_path() /
          fmt::format("serve_{}_{}_{}", name, getpid(),
                      ::testing::UnitTest::GetInstance()->current_test_info()->name()))
      .string();
}

ServeOptions FastOptions() {
  ServeOptions o;
  o.link.speed = std::numeric_limits<double>::infinity();
  o.link.machine.link_timeout = 400ms;
  o.link.machine.capacity = 64;
  // At --speed max a dry spell is an underrun only after this much wall time: long enough that
  // a loaded test machine does not make one out of a host that sends everything.
  o.link.underrun_after = 1s;
  o.link_path = TempPath("link");
  return o;
}

using test_support::ExecutedLog;

// A simulator and a host on its pty, with every executed command logged.
struct Rig {
  explicit Rig(const ServeOptions& options) {
    auto s = Server::Start(options, [this](uint64_t i, const Command& c) { log.Add(i, c); });
    EXPECT_TRUE(s) << s.error().ToString();
    if (!s) return;
    server = std::move(*s);
    host = std::make_unique<Host>(server->host_path());
  }
  bool ok() const { return server && host && host->ok(); }
  nlohmann::json Control(const nlohmann::json& request) {
    return nlohmann::json::parse(server->Control(request.dump()));
  }
  // Runs `program` to its end; false (with a failure) when the host did not see it executed.
  bool RunToEnd(const std::vector<Command>& program, hwlink::Duration timeout = 15s) {
    host->Submit(program, 0, program.size());
    const bool done =
        host->WaitFor([&](Host& h) { return h.exec_next_locked() == program.size(); }, timeout);
    EXPECT_TRUE(done) << "the host saw " << host->exec_next() << " of " << program.size()
                      << " commands executed";
    return done;
  }

  ExecutedLog log;
  std::unique_ptr<Server> server;
  std::unique_ptr<Host> host;
};

// Every command of `program` executed once, in order, with the indices from 0.
void ExpectExactlyOnceInOrder(const std::vector<std::pair<uint64_t, Command>>& log,
                              const std::vector<Command>& program) {
  ASSERT_EQ(log.size(), program.size());
  for (size_t i = 0; i < log.size(); ++i) {
    ASSERT_EQ(log[i].first, i) << "command " << i << " executed out of order";
    ASSERT_TRUE(log[i].second == program[i]) << "command " << i << " arrived changed";
  }
}

const HostEvent* FindFault(const std::vector<HostEvent>& events, hwlink::FaultCode code) {
  for (const HostEvent& e : events) {
    if (e.kind == HostEvent::Kind::kFault && e.fault.code == code) return &e;
  }
  return nullptr;
}

TEST(ServeLink, StreamsAProgramExactlyOnceInOrder) {
  const std::vector<Command> program = MakeProgram(6, 20);
  Rig rig(FastOptions());
  ASSERT_TRUE(rig.ok());
  ASSERT_TRUE(rig.RunToEnd(program));
  ExpectExactlyOnceInOrder(rig.log.Get(), program);
  Result<BuildReport> report = rig.server->Report();
  ASSERT_TRUE(report);
  EXPECT_EQ(report->commands_executed, program.size());
  EXPECT_EQ(report->last_executed_index, static_cast<int64_t>(program.size() - 1));
  EXPECT_TRUE(report->completed);
  EXPECT_GT(report->link.frames_received, 0u);
  EXPECT_EQ(report->link.crc_errors, 0u);
  EXPECT_TRUE(report->underruns.empty()) << "no underrun on a host that sends everything";
}

TEST(ServeLink, SimulatedTimeAtMaxSpeedIsTheMachinesOwn) {
  const std::vector<Command> program = MakeProgram(4, 10);
  const double own = OwnTotalSeconds(program);
  Rig rig(FastOptions());
  ASSERT_TRUE(rig.ok());
  ASSERT_TRUE(rig.RunToEnd(program));
  Result<BuildReport> report = rig.server->Report();
  ASSERT_TRUE(report);
  EXPECT_GT(own, 100.0) << "heating alone takes minutes";
  EXPECT_NEAR(report->total_time_s, own, 1e-9 * own);
  // The status line reports the same simulated seconds.
  nlohmann::json status = rig.Control({{"op", "status"}});
  ASSERT_TRUE(status["ok"].get<bool>()) << status.dump();
  EXPECT_NEAR(status["status"]["simulated_s"].get<double>(), own, 1e-9 * own);
}

TEST(ServeLink, TemperaturesReachTheHostInUrgentAck) {
  // Heat the liquefier to 270 C (waited for), then ask for the status.
  const std::vector<Command> program = {
      hwlink::SetTemperature{hwlink::Heater::kLiquefier, 2700, true},
      hwlink::SetTemperature{hwlink::Heater::kChamber, 700, false}};
  Rig rig(FastOptions());
  ASSERT_TRUE(rig.ok());
  ASSERT_TRUE(rig.RunToEnd(program));
  rig.host->Urgent(hwlink::UrgentOp::kStatus);
  ASSERT_TRUE(
      rig.host->WaitFor([](Host& h) { return h.has_event_locked(HostEvent::Kind::kUrgentDone); }));
  for (const HostEvent& e : rig.host->events()) {
    if (e.kind != HostEvent::Kind::kUrgentDone) continue;
    EXPECT_NEAR(e.urgent.liquefier_decidegrees, 2700, 25) << "within the wait's tolerance";
    EXPECT_LT(e.urgent.chamber_decidegrees, 300) << "the chamber has only just been switched on";
  }
}

TEST(ServeLink, RealTimeSpeedPacesExecution) {
  // DWELLs of 300 ms simulated at --speed 2 take 150 ms of wall time each.
  std::vector<Command> program = {hwlink::Dwell{300}, hwlink::Dwell{300}, hwlink::End{}};
  ServeOptions o = FastOptions();
  o.link.speed = 2.0;
  Rig rig(o);
  ASSERT_TRUE(rig.ok());
  const auto start = hwlink::Clock::now();
  ASSERT_TRUE(rig.RunToEnd(program));
  const double wall = std::chrono::duration<double>(hwlink::Clock::now() - start).count();
  EXPECT_GE(wall, 0.29);
  EXPECT_LT(wall, 2.0);
  Result<BuildReport> report = rig.server->Report();
  ASSERT_TRUE(report);
  EXPECT_GE(report->total_time_s, 0.6);
}

TEST(ServeLink, UnderrunWhenTheHostStopsSending) {
  const std::vector<Command> program = MakeProgram(3, 5);
  ServeOptions o = FastOptions();
  o.link.underrun_after = 50ms;
  Rig rig(o);
  ASSERT_TRUE(rig.ok());
  const size_t half = 3 + 1 + 2 * 5;  // through the first layer: building, then dry
  rig.host->Submit(program, 0, half);
  ASSERT_TRUE(rig.host->WaitFor([&](Host& h) { return h.exec_next_locked() == half; }));
  std::this_thread::sleep_for(200ms);  // longer than underrun_after (50 ms)
  Result<BuildReport> report = rig.server->Report();
  ASSERT_TRUE(report);
  ASSERT_FALSE(report->underruns.empty());
  EXPECT_EQ(report->underruns.back().z_step, 1u);
  EXPECT_GT(report->underruns.back().x_mm, 0.0) << "where the head waits";
  rig.host->Submit(program, half, program.size());
  ASSERT_TRUE(rig.host->WaitFor([&](Host& h) { return h.exec_next_locked() == program.size(); }));
  ExpectExactlyOnceInOrder(rig.log.Get(), program);
}

TEST(ServeLink, UnderrunAtAFiniteSpeedAsSoonAsTheQueueRunsDry) {
  const std::vector<Command> program = {hwlink::Home{}, hwlink::ZStep{254, 254},
                                        hwlink::Travel{{20000, 20000}, 2000},
                                        hwlink::Road{600, 3000, {{30000, 20000}}}};
  ServeOptions o = FastOptions();
  o.link.speed = 100.0;  // HOME's 15 s take 150 ms
  Rig rig(o);
  ASSERT_TRUE(rig.ok());
  ASSERT_TRUE(rig.RunToEnd(program));
  std::this_thread::sleep_for(50ms);
  Result<BuildReport> report = rig.server->Report();
  ASSERT_TRUE(report);
  ASSERT_EQ(report->underruns.size(), 1u);
  EXPECT_EQ(report->underruns[0].z_step, 1u);
  EXPECT_NEAR(report->underruns[0].x_mm, 30.0, 1e-9) << "the head waits where the road ended";
  EXPECT_GT(report->total_time_s, report->underruns[0].at_s) << "idle time passes while dry";
}

TEST(ServeLink, FilamentRunOutIsReportedAsFault4AtTheRoad) {
  const std::vector<Command> program = MakeProgram(2, 4);
  Rig rig(FastOptions());
  ASSERT_TRUE(rig.ok());
  nlohmann::json a = rig.Control({{"op", "fault"}, {"kind", "filament-out"}, {"after_mm3", 0}});
  ASSERT_TRUE(a["ok"].get<bool>()) << a.dump();
  rig.host->Submit(program, 0, program.size());
  ASSERT_TRUE(
      rig.host->WaitFor([](Host& h) { return h.has_event_locked(HostEvent::Kind::kFault); }));
  const std::vector<HostEvent> events = rig.host->events();
  const HostEvent* f = FindFault(events, hwlink::FaultCode::kFilamentOut);
  ASSERT_NE(f, nullptr);
  // The first ROAD: HOME, two temperatures, Z_STEP, TRAVEL, then the road at index 5.
  EXPECT_EQ(f->fault.index, 5u);
  EXPECT_EQ(rig.host->exec_next(), 5u);
  // A new spool and RESUME: the build goes on and completes.
  ASSERT_TRUE(rig.Control({{"op", "clear"}, {"kind", "filament"}})["ok"].get<bool>());
  rig.host->Urgent(hwlink::UrgentOp::kResume);
  ASSERT_TRUE(rig.host->WaitFor([&](Host& h) { return h.exec_next_locked() == program.size(); }));
  ExpectExactlyOnceInOrder(rig.log.Get(), program);
}

TEST(ServeLink, HeaterFailureIsReportedAsFault2) {
  const std::vector<Command> program = MakeProgram(2, 4);
  Rig rig(FastOptions());
  ASSERT_TRUE(rig.ok());
  ASSERT_TRUE(rig.Control({{"op", "fault"}, {"kind", "heater-liquefier"}})["ok"].get<bool>());
  rig.host->Submit(program, 0, program.size());
  ASSERT_TRUE(
      rig.host->WaitFor([](Host& h) { return h.has_event_locked(HostEvent::Kind::kFault); }));
  const std::vector<HostEvent> events = rig.host->events();
  const HostEvent* f = FindFault(events, hwlink::FaultCode::kHeaterFailure);
  ASSERT_NE(f, nullptr);
  EXPECT_EQ(f->fault.index, 2u) << "the liquefier's wait notices first";
  EXPECT_NE(f->fault.message.find("liquefier"), std::string::npos) << f->fault.message;
  EXPECT_EQ(rig.host->exec_next(), 2u);
  // Repaired, RESUME carries on to the end, each command once.
  ASSERT_TRUE(rig.Control({{"op", "clear"}, {"kind", "heater"}})["ok"].get<bool>());
  rig.host->Urgent(hwlink::UrgentOp::kResume);
  ASSERT_TRUE(
      rig.host->WaitFor([&](Host& h) { return h.exec_next_locked() == program.size(); }, 15s));
  ExpectExactlyOnceInOrder(rig.log.Get(), program);
}

TEST(ServeLink, DisconnectClosesThePtyAndTheHostReconnectsBehindTheSymlink) {
  const std::vector<Command> program = MakeProgram(6, 20);
  ServeOptions o = FastOptions();
  FaultSpec unplug;
  unplug.kind = FaultKind::kDisconnect;
  unplug.after_bytes = 1500;
  unplug.lasts = 200ms;
  o.link.faults.push_back(unplug);
  Rig rig(o);
  ASSERT_TRUE(rig.ok());
  ASSERT_TRUE(rig.RunToEnd(program));
  ExpectExactlyOnceInOrder(rig.log.Get(), program);
  const hwlink::TransportStatus ts = rig.host->transport_status();
  EXPECT_EQ(ts.disconnects, 1u);
  EXPECT_EQ(ts.opens, 2u);
  EXPECT_GE(ts.open_failures, 1u) << "the symlink is gone while unplugged";
  EXPECT_GE(rig.host->stats().handshakes, 2u);
  Result<BuildReport> report = rig.server->Report();
  ASSERT_TRUE(report);
  EXPECT_EQ(report->link.disconnects, 1u);
  EXPECT_TRUE(fs::is_symlink(o.link_path));
}

TEST(ServeLink, ScheduledFaultsStrikeAtTheirWallTimeAndEnd) {
  ServeOptions o = FastOptions();
  Result<FaultSpec> stall = ParseFaultFlag("--fault", "stall@500ms+500ms");
  ASSERT_TRUE(stall);
  o.link.faults.push_back(*stall);
  Rig rig(o);
  ASSERT_TRUE(rig.ok());
  const auto stalled = [&] {
    return rig.Control({{"op", "status"}})["status"]["stall"].get<bool>();
  };
  EXPECT_FALSE(stalled());
  std::this_thread::sleep_for(750ms);
  EXPECT_TRUE(stalled());
  std::this_thread::sleep_for(500ms);
  EXPECT_FALSE(stalled()) << "the stall lasts 500 ms";
}

TEST(ServeLink, PowerLossIsSeenInTheHandshakeWithTheLostIndices) {
  const std::vector<Command> program = MakeProgram(4, 10);
  Rig rig(FastOptions());
  ASSERT_TRUE(rig.ok());
  const size_t part = 20;
  rig.host->Submit(program, 0, part);
  ASSERT_TRUE(rig.host->WaitFor([&](Host& h) { return h.exec_next_locked() == part; }));
  ASSERT_TRUE(
      rig.Control({{"op", "fault"}, {"kind", "power-loss"}, {"lasts_ms", 100}})["ok"].get<bool>());
  rig.host->Submit(program, part, program.size());
  // The restarted machine ignores DATA until a handshake; the host times out, shakes hands and
  // learns that everything it had executed is forgotten.
  ASSERT_TRUE(
      rig.host->WaitFor([](Host& h) { return h.state_locked() == hwlink::HostState::kFailed; }));
  std::string message;
  for (const HostEvent& e : rig.host->events()) {
    if (e.kind == HostEvent::Kind::kFailed) message = e.message;
  }
  EXPECT_NE(message.find(std::to_string(part)), std::string::npos) << message;
  nlohmann::json status = rig.Control({{"op", "status"}});
  EXPECT_EQ(status["status"]["exec_next"].get<uint64_t>(), 0u) << status.dump();
  EXPECT_EQ(status["status"]["recv_next"].get<uint64_t>(), 0u) << status.dump();
  ExpectExactlyOnceInOrder(rig.log.Get(), {program.begin(), program.begin() + part});
  Result<BuildReport> report = rig.server->Report();
  ASSERT_TRUE(report);
  bool recorded = false;
  for (const FaultRecord& f : report->faults) recorded = recorded || f.kind == "power-loss";
  EXPECT_TRUE(recorded);
  EXPECT_TRUE(report->underruns.empty()) << "a restart is not an underrun";
}

TEST(ServeLink, MuteMachineLosesTheLinkAndRecoversWhenCleared) {
  const std::vector<Command> program = MakeProgram(3, 10);
  Rig rig(FastOptions());
  ASSERT_TRUE(rig.ok());
  rig.host->Submit(program, 0, 10);
  ASSERT_TRUE(rig.host->WaitFor([](Host& h) { return h.exec_next_locked() == 10; }));
  ASSERT_TRUE(rig.Control({{"op", "fault"}, {"kind", "mute"}})["ok"].get<bool>());
  rig.host->Submit(program, 10, program.size());
  ASSERT_TRUE(
      rig.host->WaitFor([](Host& h) { return h.has_event_locked(HostEvent::Kind::kLinkLost); }));
  ASSERT_TRUE(rig.Control({{"op", "clear"}, {"kind", "mute"}})["ok"].get<bool>());
  ASSERT_TRUE(rig.host->WaitFor([&](Host& h) { return h.exec_next_locked() == program.size(); }));
  ExpectExactlyOnceInOrder(rig.log.Get(), program);
}

TEST(ServeLink, StallStopsExecutionWhileTheLinkStaysUp) {
  const std::vector<Command> program = MakeProgram(3, 10);
  Rig rig(FastOptions());
  ASSERT_TRUE(rig.ok());
  ASSERT_TRUE(
      rig.Control({{"op", "fault"}, {"kind", "stall"}, {"lasts_ms", 600}})["ok"].get<bool>());
  rig.host->Submit(program, 0, program.size());
  std::this_thread::sleep_for(400ms);  // the host's link timeout: heartbeats keep it up
  EXPECT_EQ(rig.host->exec_next(), 0u);
  nlohmann::json status = rig.Control({{"op", "status"}});
  EXPECT_TRUE(status["status"]["stall"].get<bool>());
  EXPECT_GT(status["status"]["queued_commands"].get<uint64_t>(), 0u);
  ASSERT_TRUE(rig.host->WaitFor([&](Host& h) { return h.exec_next_locked() == program.size(); }));
  for (const HostEvent& e : rig.host->events()) {
    EXPECT_NE(e.kind, HostEvent::Kind::kLinkLost) << "a stalled machine still answers";
  }
  ExpectExactlyOnceInOrder(rig.log.Get(), program);
}

TEST(ServeLink, BitErrorsAndDropsStillDeliverTheProgramExactlyOnce) {
  const std::vector<Command> program = MakeProgram(10, 40);
  ServeOptions o = FastOptions();
  o.link.noise.bit_error_rate = 1e-4;
  o.link.noise.drop_rate = 0.01;
  o.link.seed = 7;
  Rig rig(o);
  ASSERT_TRUE(rig.ok());
  ASSERT_TRUE(rig.RunToEnd(program, 30s));
  ExpectExactlyOnceInOrder(rig.log.Get(), program);
  nlohmann::json status = rig.Control({{"op", "status"}});
  EXPECT_GT(status["status"]["bits_flipped"].get<uint64_t>(), 0u) << status.dump();
  EXPECT_GT(status["status"]["bytes_dropped"].get<uint64_t>(), 0u) << status.dump();
  Result<BuildReport> report = rig.server->Report();
  ASSERT_TRUE(report);
  EXPECT_GT(report->link.crc_errors + report->link.naks_sent, 0u);
}

// Sends `request` on the control socket and reads one answer line.
std::string Ask(int fd, const std::string& request) {
  EXPECT_EQ(::send(fd, request.data(), request.size(), MSG_NOSIGNAL),
            static_cast<ssize_t>(request.size()));
  std::string line;
  char c;
  while (::recv(fd, &c, 1, 0) == 1 && c != '\n') line.push_back(c);
  return line;
}

TEST(ServeLink, ControlSocketRefusesMalformedRequestsAndKeepsServing) {
  ServeOptions o = FastOptions();
  o.control_path = TempPath("ctl");
  Rig rig(o);
  ASSERT_TRUE(rig.ok());
  const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
  ASSERT_GE(fd, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::snprintf(addr.sun_path, sizeof addr.sun_path, "%s", o.control_path.c_str());
  ASSERT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  for (const std::string bad : {"{\"op\": \"report\"\n", "[1, 2]\n", "{\"op\": \"explode\"}\n",
                                "{\"op\": \"fault\", \"kind\": \"gremlins\"}\n",
                                "{\"op\": \"noise\", \"bit_error_rate_per_bit\": 2}\n"}) {
    nlohmann::json a = nlohmann::json::parse(Ask(fd, bad), nullptr, false);
    ASSERT_FALSE(a.is_discarded()) << bad;
    EXPECT_FALSE(a["ok"].get<bool>()) << bad;
    EXPECT_FALSE(a["error"].get<std::string>().empty()) << bad;
  }
  // A line longer than the bound is refused, and the next one is served.
  const std::string huge(ControlSocket::kMaxLineBytes + 10, 'x');
  nlohmann::json a = nlohmann::json::parse(Ask(fd, huge + "\n"), nullptr, false);
  EXPECT_FALSE(a["ok"].get<bool>());
  a = nlohmann::json::parse(Ask(fd, "{\"op\": \"report\"}\n"), nullptr, false);
  ASSERT_TRUE(a["ok"].get<bool>()) << a.dump();
  EXPECT_EQ(a["report"]["commands_executed"].get<uint64_t>(), 0u) << a.dump();
  ::close(fd);
  const std::vector<Command> program = MakeProgram(1, 3);
  ASSERT_TRUE(rig.RunToEnd(program));
  rig.host.reset();
  rig.server->Stop();
  EXPECT_FALSE(fs::exists(fs::symlink_status(o.control_path))) << "the socket is removed";
  rig.server.reset();
  EXPECT_FALSE(fs::exists(fs::symlink_status(o.link_path))) << "the symlink is removed";
}

TEST(ServeLink, APlateSensorAndARoadGaugeReportOverTheLink) {
  ServeOptions o = FastOptions();
  o.link.plate_sensor = true;
  o.link.road_gauge = true;
  Rig rig(o);
  ASSERT_TRUE(rig.ok());
  // An empty plate at power-up, and a part on it once a road is laid.
  const auto plate_reported = [](Host& h, hwlink::PlateState state) {
    for (const HostEvent& e : h.events_locked()) {
      if (e.kind == HostEvent::Kind::kPlate && e.plate == state) return true;
    }
    return false;
  };
  ASSERT_TRUE(rig.host->WaitFor(
      [&](Host& h) { return plate_reported(h, hwlink::PlateState::kClear); }, 5s));
  nlohmann::json again = rig.Control({{"op", "plate-clear"}});
  EXPECT_TRUE(again["ok"].get<bool>()) << "an empty plate can be cleared again";
  const std::vector<Command> program = MakeProgram(3, 5);
  ASSERT_TRUE(rig.RunToEnd(program));
  ASSERT_TRUE(rig.host->WaitFor(
      [&](Host& h) { return plate_reported(h, hwlink::PlateState::kOccupied); }, 5s));
  EXPECT_EQ(rig.Control({{"op", "status"}})["status"]["plate"], "occupied");
  // Every road laid is reported once, in order, with what was commanded and what was laid.
  std::vector<hwlink::MachineReport> reports;
  ASSERT_TRUE(rig.host->WaitFor(
      [&](Host& h) {
        reports.clear();
        for (const HostEvent& e : h.events_locked()) {
          if (e.kind == HostEvent::Kind::kReport) reports.push_back(e.report);
        }
        return reports.size() >= 15;
      },
      5s));
  ASSERT_EQ(reports.size(), 15u);
  size_t k = 0;
  for (size_t i = 0; i < program.size(); ++i) {
    const auto* road = std::get_if<hwlink::Road>(&program[i]);
    if (!road) continue;
    ASSERT_LT(k, reports.size());
    const hwlink::MeasuredRoad& m = reports[k].road;
    EXPECT_EQ(reports[k].number, k);
    EXPECT_EQ(m.index, i);
    EXPECT_EQ(m.commanded_width_um, road->width_um);
    EXPECT_EQ(m.flow_nl_s, road->flow_nl_s);
    EXPECT_EQ(m.thickness_um, 254);
    EXPECT_GT(m.measured_width_um, 0);
    ++k;
  }
  // The simulated operator takes the part off.
  nlohmann::json cleared = rig.Control({{"op", "plate-clear"}});
  ASSERT_TRUE(cleared["ok"].get<bool>()) << cleared.dump();
  EXPECT_TRUE(rig.host->WaitFor(
      [&](Host& h) {
        std::optional<hwlink::PlateState> last;
        for (const HostEvent& e : h.events_locked()) {
          if (e.kind == HostEvent::Kind::kPlate) last = e.plate;
        }
        return last == hwlink::PlateState::kClear;
      },
      5s));
  EXPECT_EQ(rig.Control({{"op", "status"}})["status"]["plate"], "clear");
}

TEST(ServeLink, AnAbortEndsALongHeaterWaitAtOnce) {
  ServeOptions o = FastOptions();
  o.link.speed = 1.0;  // the wait for 270 C takes minutes of real time
  Rig rig(o);
  ASSERT_TRUE(rig.ok());
  const std::vector<Command> program = {
      hwlink::SetTemperature{hwlink::Heater::kLiquefier, 2700, true}, hwlink::Dwell{10}};
  rig.host->Submit(program, 0, 1);
  ASSERT_TRUE(rig.host->WaitFor(
      [&](Host&) {
        return rig.Control({{"op", "status"}})["status"]["queued_commands"] == 1;
      },
      5s));
  std::this_thread::sleep_for(200ms);  // the wait is under way
  rig.host->Urgent(hwlink::UrgentOp::kAbort);
  ASSERT_TRUE(
      rig.host->WaitFor([](Host& h) { return h.has_event_locked(HostEvent::Kind::kAborted); }, 5s));
  const uint64_t next = rig.host->exec_next();
  const auto start = std::chrono::steady_clock::now();
  rig.host->Submit(program, 1, 2);
  ASSERT_TRUE(rig.host->WaitFor([&](Host& h) { return h.exec_next_locked() == next + 1; }, 10s))
      << "the dwell after the abort never ran";
  EXPECT_LT(std::chrono::steady_clock::now() - start, 5s);
  const auto log = rig.log.Get();
  ASSERT_EQ(log.size(), 1u) << "the aborted wait is not counted as executed";
  EXPECT_EQ(log[0].second, Command(hwlink::Dwell{10}));
}

TEST(ServeLink, WithoutASensorThePlateIsUnknownAndCannotBeCleared) {
  Rig rig(FastOptions());
  ASSERT_TRUE(rig.ok());
  nlohmann::json refused = rig.Control({{"op", "plate-clear"}});
  EXPECT_FALSE(refused["ok"].get<bool>());
  EXPECT_EQ(refused["error"], "this machine has no plate sensor (serve it with --plate-sensor)");
  ASSERT_TRUE(rig.RunToEnd(MakeProgram(1, 3)));
  EXPECT_EQ(rig.Control({{"op", "status"}})["status"]["plate"], "unknown");
  for (const HostEvent& e : rig.host->events()) EXPECT_NE(e.kind, HostEvent::Kind::kReport);
}

}  // namespace
}  // namespace fdm::sim
