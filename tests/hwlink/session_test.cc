// Byte-level tests of the two session state machines, host and machine, wired back to back
// through a filter that can drop, corrupt, duplicate, reorder or inject bytes per frame. Time is
// a fake clock; invariants of both sides are checked after every exchange.
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <optional>
#include <random>
#include <utility>
#include <vector>

#include "fdm/hwlink/host_session.h"
#include "fdm/hwlink/machine_session.h"
#include "session_link.h"

namespace fdm::hwlink {
namespace {

using namespace std::chrono_literals;

using namespace link_test;

TEST(Session, HandshakeReportsTheMachine) {
  Link link;
  link.Connect();
  std::vector<HostEvent> ev = link.HostEvents(HostEvent::Kind::kConnected);
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_EQ(ev[0].message, "test-machine");
  EXPECT_EQ(link.host.machine().capacity, 32);
  EXPECT_EQ(link.host.machine().resolution_nm, 1000u);
  EXPECT_EQ(link.host.credit_limit(), 32u);
  EXPECT_TRUE(link.machine.linked());
}

TEST(Session, CleanStreamExecutesTheProgramOnce) {
  Link link;
  link.Connect();
  std::vector<Command> program = Program(500);
  link.StreamAndExpectExecuted(program);
  EXPECT_EQ(link.host.exec_next(), 500u);
  LinkStats s = link.host.stats();
  EXPECT_EQ(s.retransmitted_commands, 0u);
  EXPECT_EQ(s.commands_tx, 500u);
  EXPECT_EQ(link.machine.stats().crc_errors, 0u);
}

// Small frames, so that a lost one has frames behind it.
HostConfig SmallFrameHostConfig() {
  HostConfig hc = TestHostConfig();
  hc.max_payload = 32;
  hc.min_payload = 32;
  return hc;
}

// Streams 40 commands with the second DATA frame lost; all must execute once, in order.
void StreamWithTheSecondDataFrameLost(Link& link) {
  link.Connect();
  int data_frames = 0;
  link.to_machine = Dropping(FrameType::kData, [&] { return ++data_frames == 2; });  // lost
  std::vector<Command> program = Program(40);
  link.StreamAndExpectExecuted(program);
  link.to_machine = nullptr;
}

TEST(Session, LostFrameIsNakedAndResent) {
  Link link(SmallFrameHostConfig(), TestMachineConfig(200));
  StreamWithTheSecondDataFrameLost(link);
  EXPECT_GE(link.machine.stats().naks_tx, 1u);
  EXPECT_GE(link.host.stats().fast_retransmits, 1u);
}

TEST(Session, LostLastFrameIsResentOnTimeout) {
  Link link;
  link.Connect();
  bool dropped = false;
  link.to_machine = Dropping(FrameType::kData, [&] { return !std::exchange(dropped, true); });
  std::vector<Command> program = {Home{}};
  link.Submit(program);
  link.Pump();
  EXPECT_TRUE(link.executed.empty());
  link.RunUntilExecuted(1);
  link.ExpectExecuted(program);
  EXPECT_EQ(link.host.stats().timeouts, 1u);
  EXPECT_EQ(link.machine.stats().naks_tx, 0u);
}

TEST(Session, CorruptedCrcIsDroppedAndRecovered) {
  Link link;
  link.Connect();
  int n = 0;
  link.to_machine = [&](Frame f) -> std::vector<Frame> {
    if (TypeOf(f) == FrameType::kData && ++n <= 3) Corrupt(f);
    return {f};
  };
  std::vector<Command> program = Program(100);
  link.StreamAndExpectExecuted(program);
  EXPECT_EQ(link.machine.stats().crc_errors, 3u);
}

TEST(Session, DuplicatedFramesAreExecutedOnce) {
  Link link;
  link.Connect();
  link.to_machine = [](Frame f) -> std::vector<Frame> {
    if (TypeOf(f) == FrameType::kData) return {f, f};
    return {f};
  };
  link.to_host = [](Frame f) -> std::vector<Frame> { return {f, f}; };
  std::vector<Command> program = Program(200);
  link.Submit(program);
  link.RunUntilExecuted(program.size());
  link.Run(50ms);
  link.ExpectExecuted(program);
  EXPECT_GE(link.machine.stats().duplicates, 1u);
}

TEST(Session, ReorderedFramesAreExecutedInOrder) {
  Link link;
  link.Connect();
  std::vector<Frame> held;
  int n = 0;
  link.to_machine = [&](Frame f) -> std::vector<Frame> {
    if (TypeOf(f) != FrameType::kData) return {f};
    ++n;
    if (n % 5 == 1) {  // hold this one back and deliver it after the next
      held.push_back(f);
      return {};
    }
    std::vector<Frame> out = {f};
    out.insert(out.end(), held.begin(), held.end());
    held.clear();
    return out;
  };
  std::vector<Command> program = Program(300);
  link.StreamAndExpectExecuted(program);
  EXPECT_GE(link.machine.stats().out_of_order, 1u);
}

TEST(Session, LostAcksAreRecoveredWithoutDuplicates) {
  Link link;
  link.Connect();
  int acks = 0, dropped = 0;
  link.to_host = Dropping(FrameType::kAck, [&] {
    const bool lost = ++acks % 2 == 1;  // every other ACK lost
    dropped += lost;
    return lost;
  });
  std::vector<Command> program = Program(300);
  link.StreamAndExpectExecuted(program);
  link.Run(20ms);  // the last ACK may be lost too: the next one or a PONG tells the host
  // The losses happened, and the host still learned that everything was executed.
  EXPECT_GT(dropped, 0);
  EXPECT_EQ(link.host.exec_next(), program.size());
  EXPECT_EQ(link.host.acked(), program.size());
}

TEST(Session, GarbageBetweenFramesIsSkipped) {
  Link link;
  std::mt19937 rng(99);
  link.to_machine = [&](Frame f) -> std::vector<Frame> {
    Frame noise(rng() % 12);
    for (uint8_t& b : noise) b = static_cast<uint8_t>(rng() % 3 == 0 ? kSync : rng());
    return {noise, f};
  };
  link.to_host = link.to_machine;
  link.Run(100ms);
  ASSERT_EQ(link.host.state(), HostState::kConnected);  // a sync byte always starts a frame
  std::vector<Command> program = Program(300);
  link.StreamAndExpectExecuted(program);
  EXPECT_GT(link.machine.stats().resyncs, 0u);
  EXPECT_GT(link.host.stats().resyncs, 0u);
}

TEST(Session, WindowFullStopsSending) {
  HostConfig hc = TestHostConfig();
  hc.max_frames_in_flight = 2;
  hc.max_payload = 32;
  hc.min_payload = 32;
  Link link(hc, TestMachineConfig(200));
  link.Connect();
  bool cut = true;
  link.to_host = CutWhile(cut);
  std::vector<Command> program = Program(100);
  link.Submit(program);
  link.Pump();
  link.Tick(5ms);
  EXPECT_EQ(Count(link.frames_to_machine, FrameType::kData), 2u);
  EXPECT_EQ(link.host.frames_in_flight(), 2u);
  cut = false;
  link.RunUntilExecuted(program.size());
  link.ExpectExecuted(program);
}

TEST(Session, ExhaustedCreditsStopDataUntilSlotsFree) {
  Link link(TestHostConfig(), TestMachineConfig(8));
  link.auto_execute = false;
  link.Connect();
  std::vector<Command> program = Program(50);
  link.Submit(program);
  link.Run(300ms);  // heartbeats go on; no DATA beyond the 8 slots
  EXPECT_EQ(link.machine.queued(), 8u);
  EXPECT_EQ(link.host.sent_next(), 8u);
  EXPECT_EQ(link.host.acked(), 8u);
  EXPECT_EQ(link.host.stats().timeouts, 0u);
  EXPECT_GT(Count(link.frames_to_machine, FrameType::kPing), 1u);
  link.auto_execute = true;
  link.RunUntilExecuted(program.size());
  link.ExpectExecuted(program);
}

TEST(Session, HeartbeatTimeoutLosesTheLinkAndHandshakesAgain) {
  Link link;
  link.Connect();
  link.host.TakeEvents();
  bool cut = true;
  link.to_host = CutWhile(cut);
  const size_t pings_before = Count(link.frames_to_machine, FrameType::kPing);
  link.Run(900ms, 10ms);
  EXPECT_EQ(link.host.state(), HostState::kConnected);
  EXPECT_GE(Count(link.frames_to_machine, FrameType::kPing) - pings_before, 8u);
  link.Run(200ms, 10ms);
  EXPECT_EQ(link.host.state(), HostState::kHandshaking);
  EXPECT_EQ(link.HostEvents(HostEvent::Kind::kLinkLost).size(), 1u);
  EXPECT_GE(Count(link.frames_to_machine, FrameType::kHello), 2u);
  cut = false;
  link.Run(300ms, 10ms);
  EXPECT_EQ(link.host.state(), HostState::kConnected);
  EXPECT_EQ(link.host.stats().handshakes, 2u);
}

TEST(Session, MachineNoticesHostSilence) {
  Link link;
  link.Connect();
  link.to_machine = [](Frame) -> std::vector<Frame> { return {}; };
  link.Run(1100ms, 10ms);
  std::vector<MachineEvent> ev = link.machine.TakeEvents();
  EXPECT_TRUE(std::any_of(ev.begin(), ev.end(), [](const MachineEvent& e) {
    return e.kind == MachineEvent::Kind::kLinkLost;
  }));
}

TEST(Session, SequenceNumbersWrapAt16Bits) {
  for (uint64_t start : {uint64_t{65536 - 40}, (uint64_t{1} << 40) + 65500}) {
    HostConfig hc = TestHostConfig();
    hc.start_index = start;
    Link link(hc);
    link.Connect();
    EXPECT_EQ(link.machine.exec_next(), start);  // the idle machine adopted the host's base
    std::vector<Command> program = Program(300);
    int n = 0;
    link.to_machine =
        Dropping(FrameType::kData, [&] { return ++n % 7 == 3; });  // losses across the wrap
    link.StreamAndExpectExecuted(program, start);
    EXPECT_EQ(link.host.exec_next(), start + 300);
  }
}

TEST(Session, MajorVersionMismatchIsRefusedNamingBothVersions) {
  HostConfig hc = TestHostConfig();
  hc.major = 2;
  hc.minor = 3;
  Link link(hc);
  link.Pump();
  EXPECT_EQ(link.host.state(), HostState::kRefused);
  std::vector<HostEvent> ev = link.HostEvents(HostEvent::Kind::kRefused);
  ASSERT_EQ(ev.size(), 1u);
  const std::string ours = fmt::format("{}.{}", kProtocolMajor, kProtocolMinor);
  EXPECT_NE(ev[0].message.find(ours), std::string::npos) << ev[0].message;
  EXPECT_NE(ev[0].message.find("2.3"), std::string::npos) << ev[0].message;
  std::vector<MachineEvent> mev = link.machine.TakeEvents();
  ASSERT_FALSE(mev.empty());
  EXPECT_EQ(mev[0].kind, MachineEvent::Kind::kRefused);
  EXPECT_NE(mev[0].message.find("2.3"), std::string::npos);
  EXPECT_FALSE(link.machine.linked());
  EXPECT_FALSE(link.host.Submit(Home{}));
  link.Run(200ms, 10ms);  // a refused host stays quiet
  EXPECT_EQ(Count(link.frames_to_machine, FrameType::kHello), 1u);
}

TEST(Session, ReplyFromAFutureLayoutIsStillRefusedByName) {
  HostSession host(TestHostConfig());
  std::vector<uint8_t> hello;
  host.TakeOutbox(TimePoint{}, hello);
  // A major-3 machine whose HELLO_REPLY layout this host does not know.
  std::vector<uint8_t> payload = {'F', 'D', 'M', 'L', 3, 1, 0xEE};
  std::vector<uint8_t> reply;
  AppendFrame(reply, FrameType::kHelloReply, 0, payload);
  host.OnBytes(reply, TimePoint{});
  EXPECT_EQ(host.state(), HostState::kRefused);
  std::vector<HostEvent> ev = host.TakeEvents();
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_NE(ev[0].message.find("3.1"), std::string::npos) << ev[0].message;
}

TEST(Session, ResumeAfterReconnectStartsAtTheMachinesIndex) {
  Link link(TestHostConfig(), TestMachineConfig(64));
  link.Connect();
  link.auto_execute = false;
  std::vector<Command> program = Program(400);
  link.Submit(program);
  link.Pump();
  // The machine executes 20; then the cable is pulled while more frames are in flight.
  while (link.executed.size() < 20 && link.machine.CanExecute()) {
    link.executed.push_back({link.machine.exec_next(), link.machine.Front()});
    link.machine.PopExecuted(link.now);
  }
  bool cut = true;
  link.to_machine = CutWhile(cut);
  link.to_host = link.to_machine;
  link.Pump();
  link.host.TakeEvents();
  link.host.OnTransportDown(link.now);
  link.machine.OnTransportDown(link.now);
  // While unplugged the machine goes on with its buffer.
  link.ExecuteAll();
  const uint64_t exec_at_plug = link.machine.exec_next();
  const uint64_t recv_at_plug = link.machine.recv_next();
  cut = false;
  link.host.OnTransportUp(link.now);
  link.machine.OnTransportUp(link.now);
  link.auto_execute = true;
  link.Pump();
  std::vector<HostEvent> ev = link.HostEvents(HostEvent::Kind::kConnected);
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_EQ(ev[0].exec_next, exec_at_plug);
  EXPECT_EQ(ev[0].recv_next, recv_at_plug);
  link.RunUntilExecuted(program.size());
  link.ExpectExecuted(program);
}

TEST(Session, ResumeAfterMachineLostItsQueueResendsFromExecuted) {
  Link link(TestHostConfig(), TestMachineConfig(64));
  link.Connect();
  link.auto_execute = false;
  std::vector<Command> program = Program(300);
  link.Submit(program);
  link.Pump();
  for (int i = 0; i < 10; ++i) {
    link.executed.push_back({link.machine.exec_next(), link.machine.Front()});
    link.machine.PopExecuted(link.now);
  }
  ASSERT_GT(link.machine.recv_next(), 10u);
  // The machine restarts: it remembers what it executed, but its buffer is gone.
  MachineConfig mc = TestMachineConfig(64);
  mc.first_index = link.machine.exec_next();
  link.machine = MachineSession(mc);
  link.host.OnTransportDown(link.now);
  link.host.OnTransportUp(link.now);
  link.auto_execute = true;
  link.RunUntilExecuted(program.size());
  link.ExpectExecuted(program);
}

TEST(Session, ResumeIsRefusedWhenTheMachineNeedsCommandsThisHostNoLongerHas) {
  HostConfig hc = TestHostConfig();
  hc.start_index = 1000;
  Link link(hc);
  // A machine that still holds queued commands below the host's first index.
  MachineConfig mc = TestMachineConfig();
  mc.first_index = 500;
  link.machine = MachineSession(mc);
  // Give the machine a queued command the host does not know.
  std::vector<uint8_t> cmd;
  ASSERT_TRUE(EncodeCommand(Home{}, cmd).ok());
  std::vector<uint8_t> hello, data;
  AppendFrame(hello, FrameType::kHello, 0, EncodePayload(Hello{1, 0, 9, 500}));
  AppendFrame(data, FrameType::kData, WireIndex(500), cmd);
  link.machine.OnBytes(hello, link.now);
  link.machine.OnBytes(data, link.now);
  std::vector<uint8_t> discard;
  link.machine.TakeOutbox(link.now, discard);
  link.auto_execute = false;
  link.Pump();
  EXPECT_EQ(link.host.state(), HostState::kFailed);
  std::vector<HostEvent> ev = link.HostEvents(HostEvent::Kind::kFailed);
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_NE(ev[0].message.find("501"), std::string::npos) << ev[0].message;
  EXPECT_NE(ev[0].message.find("1000"), std::string::npos) << ev[0].message;
}

TEST(Session, RestartedHostSkipsWhatTheMachineAlreadyHas) {
  std::vector<Command> program = Program(200);
  Link link(TestHostConfig(), TestMachineConfig(64));
  link.Connect();
  link.Submit(program);
  link.RunUntilExecuted(120);
  link.auto_execute = false;
  link.Run(20ms);
  const uint64_t exec = link.machine.exec_next();
  // A new host process resumes from a checkpoint at 100 (before what the machine executed).
  HostConfig hc = TestHostConfig();
  hc.start_index = 100;
  hc.resume_checkpoint = true;
  hc.nonce = 2;
  link.host = HostSession(hc);
  link.Submit(std::vector<Command>(program.begin() + 100, program.end()));
  link.auto_execute = true;
  link.RunUntilExecuted(program.size());
  link.ExpectExecuted(program);
  EXPECT_GE(exec, 100u);
}

TEST(Session, PowerCycledMachineFailsTheSessionInsteadOfResuming) {
  Link link(TestHostConfig(), TestMachineConfig(64));
  link.Connect();
  link.Submit(Program(100));
  link.RunUntilExecuted(40);
  link.Run(20ms);
  ASSERT_GT(link.host.exec_next(), 0u);
  link.host.TakeEvents();
  // The machine loses power: it comes back idle at index 0 with nothing of the program.
  link.host.OnTransportDown(link.now);
  link.machine = MachineSession(TestMachineConfig(64));
  const size_t executed = link.executed.size();
  link.host.OnTransportUp(link.now);
  link.Run(200ms, 10ms);
  EXPECT_EQ(link.host.state(), HostState::kFailed);
  std::vector<HostEvent> ev = link.HostEvents(HostEvent::Kind::kFailed);
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_NE(ev[0].message.find("restarted"), std::string::npos) << ev[0].message;
  EXPECT_EQ(link.executed.size(), executed);  // nothing runs again
  EXPECT_EQ(link.machine.exec_next(), 0u);
}

TEST(Session, RestartedHostThatHandshakesBeforeSubmittingDropsWhatWasExecuted) {
  std::vector<Command> program = Program(200);
  Link link(TestHostConfig(), TestMachineConfig(64));
  link.Connect();
  link.Submit(program);
  link.RunUntilExecuted(120);
  link.auto_execute = false;
  link.Run(20ms);
  ASSERT_GT(link.machine.exec_next(), 100u);
  HostConfig hc = TestHostConfig();
  hc.start_index = 100;
  hc.resume_checkpoint = true;
  hc.nonce = 2;
  link.host = HostSession(hc);
  link.Connect();  // the handshake comes before the checkpoint's commands
  link.Submit(std::vector<Command>(program.begin() + 100, program.end()));
  Status s = link.host.CheckInvariants();
  ASSERT_TRUE(s.ok()) << s.ToString();
  link.auto_execute = true;
  link.RunUntilExecuted(program.size());
  link.ExpectExecuted(program);
}

TEST(Session, UrgentPauseOvertakesQueuedData) {
  Link link(TestHostConfig(), TestMachineConfig(8));
  link.auto_execute = false;
  link.Connect();
  link.Submit(Program(100));
  link.Pump();
  ASSERT_EQ(link.machine.queued(), 8u);  // credits exhausted
  ASSERT_TRUE(link.host.SendUrgent(UrgentOp::kPause).ok());
  std::vector<uint8_t> out;
  link.host.TakeOutbox(link.now, out);
  std::vector<Frame> frames = SplitFrames(out);
  ASSERT_FALSE(frames.empty());
  EXPECT_EQ(TypeOf(frames[0]), FrameType::kUrgent);
  link.machine.OnBytes(out, link.now);
  EXPECT_TRUE(link.machine.paused());
  EXPECT_FALSE(link.machine.CanExecute());
  link.Pump();
  std::vector<HostEvent> ev = link.HostEvents(HostEvent::Kind::kUrgentDone);
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_EQ(ev[0].urgent.state, MachineState::kPaused);
  link.auto_execute = true;
  link.Run(50ms);
  EXPECT_TRUE(link.executed.empty());  // paused
  ASSERT_TRUE(link.host.SendUrgent(UrgentOp::kResume).ok());
  link.RunUntilExecuted(100);
  EXPECT_EQ(link.executed.size(), 100u);
}

TEST(Session, StatusReportsTheTemperaturesTheMachineSet) {
  Link link;
  link.Connect();
  link.machine.SetTemperatures(2715, -45);  // 271.5 C liquefier, -4.5 C chamber
  ASSERT_TRUE(link.host.SendUrgent(UrgentOp::kStatus).ok());
  link.Pump();
  std::vector<HostEvent> ev = link.HostEvents(HostEvent::Kind::kUrgentDone);
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_EQ(ev[0].urgent.op, UrgentOp::kStatus);
  EXPECT_EQ(ev[0].urgent.liquefier_decidegrees, 2715);
  EXPECT_EQ(ev[0].urgent.chamber_decidegrees, -45);
}

TEST(Session, AbortRetiresTheDiscardedIndicesSoALateFrameIsNeverExecuted) {
  Link link(TestHostConfig(), TestMachineConfig(16));
  link.auto_execute = false;
  link.Connect();
  std::vector<Command> program = Program(100);
  link.Submit(program);
  link.Pump();
  ASSERT_EQ(link.machine.recv_next(), 16u);
  auto data = std::find_if(link.frames_to_machine.begin(), link.frames_to_machine.end(),
                           [](const Frame& f) { return TypeOf(f) == FrameType::kData; });
  ASSERT_NE(data, link.frames_to_machine.end());
  const Frame stale = *data;  // holds commands 0.. from before the abort
  for (int i = 0; i < 5; ++i) {
    link.executed.push_back({link.machine.exec_next(), link.machine.Front()});
    link.machine.PopExecuted(link.now);
  }
  ASSERT_TRUE(link.host.SendUrgent(UrgentOp::kAbort).ok());
  EXPECT_FALSE(link.host.Submit(Home{}));  // no new commands while the abort is in flight
  link.Pump();
  std::vector<HostEvent> ev = link.HostEvents(HostEvent::Kind::kAborted);
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_EQ(ev[0].exec_next, 5u);   // first discarded
  EXPECT_EQ(ev[0].recv_next, 16u);  // one past the highest index ever sent
  EXPECT_EQ(ev[0].urgent.retired_from, 5u);
  EXPECT_EQ(link.machine.queued(), 0u);
  EXPECT_EQ(link.machine.exec_next(), 16u);
  EXPECT_EQ(link.host.next_index(), 16u);
  EXPECT_EQ(link.host.exec_next(), 16u);
  // A late duplicate of a frame from before the abort: its indices are retired.
  link.machine.OnBytes(stale, link.now);
  EXPECT_EQ(link.machine.queued(), 0u);
  // The new program continues at index 16; none of the aborted commands ever runs.
  std::vector<Command> next = Program(30, 99);
  link.Submit(next);
  link.auto_execute = true;
  link.RunUntilExecuted(35);
  ASSERT_EQ(link.executed.size(), 35u);
  for (size_t i = 0; i < 30; ++i) {
    EXPECT_EQ(link.executed[5 + i].first, 16 + i);
    EXPECT_EQ(link.executed[5 + i].second, next[i]);
  }
  EXPECT_EQ(link.host.exec_next(), 46u);
}

TEST(Session, UrgentAckLostAtAnUnplugIsNotCarriedOutAgain) {
  Link link;
  link.Connect();
  link.machine.RaiseFault(FaultCode::kAxisLimit, "x limit", link.now);
  link.Pump();
  bool drop_acks = true;
  link.to_host = Dropping(FrameType::kUrgentAck, [&] { return drop_acks; });
  ASSERT_TRUE(link.host.SendUrgent(UrgentOp::kResume).ok());
  link.Pump();
  ASSERT_NE(link.machine.state(), MachineState::kFault);  // done; its URGENT_ACK lost
  link.host.OnTransportDown(link.now);
  link.machine.OnTransportDown(link.now);
  link.machine.RaiseFault(FaultCode::kFilamentOut, "filament out", link.now);
  drop_acks = false;
  link.host.OnTransportUp(link.now);
  link.machine.OnTransportUp(link.now);
  link.Run(300ms, 10ms);
  EXPECT_EQ(link.host.state(), HostState::kConnected);
  EXPECT_EQ(link.machine.state(), MachineState::kFault);  // the new fault is not cleared
  EXPECT_EQ(link.HostEvents(HostEvent::Kind::kUrgentDone).size(), 1u);
  std::vector<MachineEvent> ev = link.machine.TakeEvents();
  EXPECT_EQ(
      std::count_if(ev.begin(), ev.end(),
                    [](const MachineEvent& e) { return e.kind == MachineEvent::Kind::kUrgent; }),
      1);
  // The next operation takes the next number and is carried out.
  ASSERT_TRUE(link.host.SendUrgent(UrgentOp::kResume).ok());
  link.Run(50ms, 10ms);
  EXPECT_NE(link.machine.state(), MachineState::kFault);
}

TEST(Session, NewHostContinuesTheMachinesUrgentNumbering) {
  Link link;
  link.Connect();
  ASSERT_TRUE(link.host.SendUrgent(UrgentOp::kPause).ok());
  link.Pump();
  ASSERT_TRUE(link.machine.paused());
  HostConfig hc = TestHostConfig();
  hc.nonce = 2;
  link.host = HostSession(hc);
  link.Connect();
  ASSERT_TRUE(link.host.SendUrgent(UrgentOp::kResume).ok());
  link.Run(50ms, 10ms);
  EXPECT_FALSE(link.machine.paused());
  EXPECT_EQ(link.HostEvents(HostEvent::Kind::kUrgentDone).size(), 1u);
}

TEST(Session, LostUrgentAckIsRetriedButTheOperationRunsOnce) {
  Link link;
  link.Connect();
  int dropped = 0;
  link.to_host = Dropping(FrameType::kUrgentAck, [&] { return dropped++ < 2; });
  ASSERT_TRUE(link.host.SendUrgent(UrgentOp::kPause).ok());
  link.Run(500ms);
  EXPECT_EQ(link.HostEvents(HostEvent::Kind::kUrgentDone).size(), 1u);
  std::vector<MachineEvent> ev = link.machine.TakeEvents();
  EXPECT_EQ(
      std::count_if(ev.begin(), ev.end(),
                    [](const MachineEvent& e) { return e.kind == MachineEvent::Kind::kUrgent; }),
      1);
  EXPECT_GE(Count(link.frames_to_machine, FrameType::kUrgent), 3u);
}

TEST(Session, FaultIsReportedOnceAndClearedByResume) {
  Link link;
  link.Connect();
  link.machine.RaiseFault(FaultCode::kOverTemperature, "liquefier at 312.0C", link.now);
  link.Run(500ms, 10ms);  // the fault is repeated with every PONG
  EXPECT_GE(Count(link.frames_to_host, FrameType::kFault), 3u);
  std::vector<HostEvent> ev = link.HostEvents(HostEvent::Kind::kFault);
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_EQ(ev[0].fault.code, FaultCode::kOverTemperature);
  EXPECT_EQ(ev[0].fault.message, "liquefier at 312.0C");
  EXPECT_EQ(link.machine.state(), MachineState::kFault);
  std::vector<Command> program = Program(20);
  link.Submit(program);
  link.Run(50ms);
  EXPECT_TRUE(link.executed.empty());
  ASSERT_TRUE(link.host.SendUrgent(UrgentOp::kResume).ok());
  link.RunUntilExecuted(program.size());
  link.ExpectExecuted(program);
}

TEST(Session, UndecodableCommandRaisesAFault) {
  Link link;
  link.Connect();
  std::vector<uint8_t> bad;
  AppendFrame(bad, FrameType::kData, 0, std::vector<uint8_t>{0x42, 0x00});
  link.machine.OnBytes(bad, link.now);
  EXPECT_EQ(link.machine.state(), MachineState::kFault);
  EXPECT_EQ(link.machine.recv_next(), 0u);
  link.Pump();
  std::vector<HostEvent> ev = link.HostEvents(HostEvent::Kind::kFault);
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_EQ(ev[0].fault.code, FaultCode::kInvalidCommand);
  EXPECT_NE(ev[0].message.find("0x42"), std::string::npos) << ev[0].message;
}

TEST(Session, DataBeyondTheCreditsRaisesAProtocolViolation) {
  MachineSession machine(TestMachineConfig(2));
  const TimePoint now{};
  std::vector<uint8_t> hello, data, cmds;
  AppendFrame(hello, FrameType::kHello, 0, EncodePayload(Hello{1, 0, 9, 0}));
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(EncodeCommand(Dwell{10}, cmds).ok());
  AppendFrame(data, FrameType::kData, 0, cmds);
  machine.OnBytes(hello, now);
  machine.OnBytes(data, now);
  EXPECT_EQ(machine.queued(), 2u);
  EXPECT_EQ(machine.stats().overflow_drops, 1u);
  EXPECT_EQ(machine.state(), MachineState::kFault);
  EXPECT_TRUE(machine.CheckInvariants().ok());
  std::vector<uint8_t> out;
  machine.TakeOutbox(now, out);
  FrameDecoder d;
  d.Feed(out);
  bool fault = false;
  while (auto f = d.Next()) {
    FaultReport r;
    if (f->type == FrameType::kFault && DecodePayload(f->payload, r)) {
      fault = r.code == FaultCode::kProtocolViolation;
    }
  }
  EXPECT_TRUE(fault);
}

TEST(Session, RttIsMeasuredAndTheTimeoutStaysInBounds) {
  Link link;
  link.Connect();
  link.Submit(Program(100));
  link.RunUntilExecuted(100);
  link.Run(300ms, 5ms);
  LinkStats s = link.host.stats();
  EXPECT_TRUE(s.rtt_valid);
  EXPECT_GE(s.rto, TestHostConfig().rto_min);
  EXPECT_LE(s.rto, TestHostConfig().rto_max);
}

TEST(Session, TimeoutsBackOffUpToTheMaximum) {
  Link link;
  link.Connect();
  link.to_host = [](Frame) -> std::vector<Frame> { return {}; };
  link.Submit(Program(10));
  link.Run(900ms);
  EXPECT_EQ(link.host.stats().rto, TestHostConfig().rto_max);
  EXPECT_GE(link.host.stats().timeouts, 3u);
}

TEST(Session, LossesShrinkFramesAndCleanAcksGrowThemBack) {
  Link link(TestHostConfig(), TestMachineConfig(400));
  link.Connect();
  EXPECT_EQ(link.host.payload_limit(), kMaxPayload);
  int n = 0;
  link.to_machine = Dropping(FrameType::kData, [&] { return ++n <= 2; });
  link.Submit(Program(20));
  link.Tick(1ms);
  link.Run(200ms);
  link.Submit(Program(2000));
  link.RunUntilExecuted(2020);
  EXPECT_EQ(link.host.payload_limit(), kMaxPayload);
  EXPECT_GE(link.host.stats().timeouts, 1u);
}

TEST(Session, DiagnosticsDumpNamesCountersAndFrames) {
  Link link;
  link.Connect();
  link.Submit(Program(10));
  link.RunUntilExecuted(10);
  std::string dump = link.host.DumpDiagnostics(link.now);
  EXPECT_NE(dump.find("retransmitted frames"), std::string::npos);
  EXPECT_NE(dump.find("HELLO"), std::string::npos);
  EXPECT_NE(dump.find("HELLO_REPLY"), std::string::npos);
  EXPECT_NE(dump.find("DATA"), std::string::npos);
  std::string mdump = link.machine.DumpDiagnostics(link.now);
  EXPECT_NE(mdump.find("ACK"), std::string::npos);
}

// ---- Rules a second implementation needs: long commands, new programs, malformed commands.

// The longest road that encodes within kMaxCommandSize.
Road LongestRoad() {
  Road r{400, 1800, {{1000, 1000}}};
  for (;;) {
    Road longer = r;
    longer.points.push_back({100, -100});
    std::vector<uint8_t> enc;
    if (!EncodeCommand(longer, enc).ok()) return r;
    r = longer;
  }
}

// Decodes one frame as the session test filters see it (whole and valid).
std::optional<std::pair<FrameType, std::pair<uint16_t, std::vector<uint8_t>>>> Parse(
    const Frame& f) {
  FrameDecoder d;
  d.Feed(f);
  auto v = d.Next();
  if (!v) return std::nullopt;
  return std::make_pair(
      v->type, std::make_pair(v->seq, std::vector<uint8_t>(v->payload.begin(), v->payload.end())));
}

TEST(Session, CommandLongerThanThePayloadLimitGoesAloneInAFrame) {
  HostConfig hc = TestHostConfig();
  hc.max_payload = 32;  // the smallest limit, on a line that keeps it there
  hc.min_payload = 32;
  MachineConfig mc = TestMachineConfig(64);
  mc.max_payload = 32;
  Link link(hc, mc);
  link.Connect();
  const Road road = LongestRoad();
  std::vector<uint8_t> enc;
  ASSERT_TRUE(EncodeCommand(road, enc).ok());
  ASSERT_GT(enc.size(), 230u);
  std::vector<Command> program;
  for (int i = 0; i < 30; ++i) {
    program.push_back(Dwell{static_cast<uint32_t>(i)});
    program.push_back(road);
    if (i % 3 == 0) program.push_back(road);
  }
  int n = 0;
  size_t long_frames = 0;
  link.to_machine = [&](Frame f) -> std::vector<Frame> {
    if (TypeOf(f) != FrameType::kData) return {f};
    if (++n % 5 == 2) return {};  // losses keep the limit at its floor
    auto parsed = Parse(f);
    if (parsed && parsed->second.second.size() > 32) {
      ++long_frames;
      EXPECT_EQ(parsed->second.second, enc) << "a long command shares its frame";
    }
    return {f};
  };
  link.Submit(program);
  link.RunUntilExecuted(program.size());
  link.ExpectExecuted(program);
  EXPECT_GE(long_frames, 40u);
  EXPECT_EQ(link.host.payload_limit(), 32u);
}

TEST(Session, NewProgramBelowTheMachinesIndicesFailsTheHandshake) {
  MachineConfig mc = TestMachineConfig();
  mc.first_index = 5000;  // a machine that has run 5000 commands of earlier programs
  Link link(TestHostConfig(), mc);
  link.Submit(Program(50));  // numbered 0..49 before the handshake
  link.Pump();
  EXPECT_EQ(link.host.state(), HostState::kFailed);
  std::vector<HostEvent> ev = link.HostEvents(HostEvent::Kind::kFailed);
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_NE(ev[0].message.find("new program numbered from 0"), std::string::npos) << ev[0].message;
  EXPECT_NE(ev[0].message.find("5000"), std::string::npos) << ev[0].message;
  EXPECT_EQ(link.machine.recv_next(), 5000u);
  EXPECT_EQ(Count(link.frames_to_machine, FrameType::kData), 0u);
}

TEST(Session, NewProgramNotYetNumberedStartsAtTheMachinesIndex) {
  MachineConfig mc = TestMachineConfig();
  mc.first_index = 5000;
  Link link(TestHostConfig(), mc);
  link.Connect();
  EXPECT_EQ(link.host.next_index(), 5000u);
  std::vector<Command> program = Program(100);
  Result<uint64_t> first = link.host.Submit(program[0]);
  ASSERT_TRUE(first);
  EXPECT_EQ(*first, 5000u);
  link.Submit(std::vector<Command>(program.begin() + 1, program.end()));
  link.RunUntilExecuted(program.size());
  link.ExpectExecuted(program, 5000);
}

TEST(Session, NewProgramAboveTheMachinesIndicesIsAdoptedByAnIdleMachine) {
  HostConfig hc = TestHostConfig();
  hc.start_index = 7000;
  MachineConfig mc = TestMachineConfig();
  mc.first_index = 5000;
  Link link(hc, mc);
  std::vector<Command> program = Program(40);
  link.Submit(program);
  link.RunUntilExecuted(program.size());
  link.ExpectExecuted(program, 7000);
}

// A DATA payload of two DWELLs and an unknown opcode.
std::vector<uint8_t> TwoCommandsAndAMalformedOne() {
  std::vector<uint8_t> p;
  EXPECT_TRUE(EncodeCommand(Dwell{10}, p).ok());
  EXPECT_TRUE(EncodeCommand(Dwell{20}, p).ok());
  p.insert(p.end(), {0x42, 0x00});
  return p;
}

// The FAULT reports in `bytes` from a machine.
std::vector<FaultReport> Faults(const std::vector<uint8_t>& bytes) {
  FrameDecoder d;
  d.Feed(bytes);
  std::vector<FaultReport> out;
  while (auto f = d.Next()) {
    FaultReport r;
    if (f->type == FrameType::kFault && DecodePayload(f->payload, r)) out.push_back(r);
  }
  return out;
}

TEST(Session, ActiveFaultIsReportedAgainWithoutPings) {
  // The FAULT sent when the fault was raised is lost and no PING comes (a host with a slow
  // heartbeat): the machine reports it again `fault_repeat` after the fault, on its own, and
  // stops once it is cleared.
  MachineSession machine(TestMachineConfig());
  TimePoint now{std::chrono::hours(1)};
  std::vector<uint8_t> hello, out;
  AppendFrame(hello, FrameType::kHello, 0, EncodePayload(Hello{1, 1, 9, 0}));
  machine.OnBytes(hello, now);
  machine.TakeOutbox(now, out);
  now += 10ms;
  machine.RaiseFault(FaultCode::kAxisLimit, "x limit", now);
  out.clear();
  machine.TakeOutbox(now, out);  // lost
  ASSERT_EQ(Faults(out).size(), 1u);
  const Duration repeat = TestMachineConfig().fault_repeat;
  EXPECT_EQ(machine.NextDeadline(), now + repeat);
  now += repeat - 1ms;
  if (machine.NextDeadline() <= now) machine.OnTimer(now);
  out.clear();
  machine.TakeOutbox(now, out);
  EXPECT_TRUE(Faults(out).empty());
  now += 1ms;
  ASSERT_LE(machine.NextDeadline(), now);
  machine.OnTimer(now);
  out.clear();
  machine.TakeOutbox(now, out);
  std::vector<FaultReport> again = Faults(out);
  ASSERT_EQ(again.size(), 1u);
  EXPECT_EQ(again[0].code, FaultCode::kAxisLimit);
  EXPECT_EQ(again[0].message, "x limit");
  // RESUME clears it: no report after that.
  std::vector<uint8_t> resume;
  AppendFrame(resume, FrameType::kUrgent, 0, EncodePayload(UrgentRequest{UrgentOp::kResume, 0}));
  machine.OnBytes(resume, now);
  out.clear();
  machine.TakeOutbox(now, out);
  EXPECT_NE(machine.state(), MachineState::kFault);
  now += 10 * repeat;
  if (machine.NextDeadline() <= now) machine.OnTimer(now);
  out.clear();
  machine.TakeOutbox(now, out);
  EXPECT_TRUE(Faults(out).empty());
}

TEST(Session, MalformedCommandKeepsTheCommandsBeforeItAndNamesItsIndex) {
  MachineSession machine(TestMachineConfig());
  const TimePoint now{};
  std::vector<uint8_t> hello, data, out;
  AppendFrame(hello, FrameType::kHello, 0, EncodePayload(Hello{1, 0, 9, 0}));
  AppendFrame(data, FrameType::kData, 0, TwoCommandsAndAMalformedOne());
  machine.OnBytes(hello, now);
  machine.OnBytes(data, now);
  EXPECT_EQ(machine.recv_next(), 2u);
  EXPECT_EQ(machine.state(), MachineState::kFault);
  machine.TakeOutbox(now, out);
  std::vector<FaultReport> faults = Faults(out);
  ASSERT_EQ(faults.size(), 1u);
  EXPECT_EQ(faults[0].code, FaultCode::kInvalidCommand);
  EXPECT_EQ(faults[0].index, 2u);
  EXPECT_NE(faults[0].message.find("command 2"), std::string::npos) << faults[0].message;
  EXPECT_NE(faults[0].message.find("0x42"), std::string::npos) << faults[0].message;
  // The good commands are acknowledged, and so is every resend of the frame: it is not silence.
  FrameDecoder d;
  d.Feed(out);
  size_t acks = 0;
  while (auto f = d.Next()) acks += f->type == FrameType::kAck && f->seq == 2;
  EXPECT_EQ(acks, 1u);
  out.clear();
  machine.OnBytes(data, now);
  machine.TakeOutbox(now, out);
  d.Feed(out);
  while (auto f = d.Next()) acks += f->type == FrameType::kAck && f->seq == 2;
  EXPECT_EQ(acks, 2u);
  EXPECT_TRUE(Faults(out).empty()) << "the same fault is not raised again";
  EXPECT_TRUE(machine.CheckInvariants().ok());
}

TEST(Session, MalformedCommandIsHeldUntilResumeAndThenResent) {
  Link link(TestHostConfig(), TestMachineConfig(64));
  link.Connect();
  // The first DATA frame arrives with its third command's opcode damaged under a valid CRC
  // (what a CRC-32 lets through once in 4 x 10^9 damaged frames).
  bool damaged = false;
  link.to_machine = [&](Frame f) -> std::vector<Frame> {
    auto parsed = Parse(f);
    if (damaged || !parsed || parsed->first != FrameType::kData) return {f};
    damaged = true;
    std::vector<uint8_t> p = parsed->second.second;
    size_t pos = 0;
    for (int k = 0; k < 2; ++k) {
      Command c;
      Result<size_t> used = DecodeCommand(std::span<const uint8_t>(p).subspan(pos), c);
      EXPECT_TRUE(used);
      pos += used ? *used : 0;
    }
    p[pos] = 0x42;
    Frame g;
    AppendFrame(g, FrameType::kData, parsed->second.first, p);
    return {g};
  };
  std::vector<Command> program = Program(30);
  link.Submit(program);
  link.Run(300ms);
  EXPECT_EQ(link.machine.state(), MachineState::kFault);
  EXPECT_EQ(link.machine.recv_next(), 2u);
  std::vector<HostEvent> ev = link.HostEvents(HostEvent::Kind::kFault);
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_EQ(ev[0].fault.code, FaultCode::kInvalidCommand);
  EXPECT_EQ(ev[0].fault.index, 2u);
  EXPECT_EQ(link.host.acked(), 2u);
  // Held: the refused command is not resent while the fault stands.
  const size_t data_frames = Count(link.frames_to_machine, FrameType::kData);
  link.Run(500ms);
  EXPECT_EQ(Count(link.frames_to_machine, FrameType::kData), data_frames);
  EXPECT_EQ(link.host.stats().timeouts, 0u);
  ASSERT_TRUE(link.host.SendUrgent(UrgentOp::kResume).ok());
  link.RunUntilExecuted(program.size());
  link.ExpectExecuted(program);
}

TEST(Session, ProtocolViolationNamesTheFirstRefusedCommand) {
  MachineSession machine(TestMachineConfig(2));
  const TimePoint now{};
  std::vector<uint8_t> hello, data, cmds, out;
  AppendFrame(hello, FrameType::kHello, 0, EncodePayload(Hello{1, 0, 9, 0}));
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(EncodeCommand(Dwell{10}, cmds).ok());
  AppendFrame(data, FrameType::kData, 0, cmds);
  machine.OnBytes(hello, now);
  machine.OnBytes(data, now);
  machine.TakeOutbox(now, out);
  std::vector<FaultReport> faults = Faults(out);
  ASSERT_EQ(faults.size(), 1u);
  EXPECT_EQ(faults[0].code, FaultCode::kProtocolViolation);
  EXPECT_EQ(faults[0].index, 2u) << faults[0].message;  // not the executing command, 0
  EXPECT_NE(faults[0].message.find("command 2"), std::string::npos) << faults[0].message;
}

TEST(Session, UnknownUnitCodeFailsTheHandshake) {
  HostSession host(TestHostConfig());
  const TimePoint now{};
  std::vector<uint8_t> out, reply;
  host.TakeOutbox(now, out);
  HelloReply r;
  r.nonce = TestHostConfig().nonce;
  r.capacity = 32;
  r.max_payload = 240;
  r.units = 1;  // not micrometres
  AppendFrame(reply, FrameType::kHelloReply, 0, EncodePayload(r));
  host.OnBytes(reply, now);
  EXPECT_EQ(host.state(), HostState::kFailed);
  std::vector<HostEvent> ev = host.TakeEvents();
  ASSERT_FALSE(ev.empty());
  EXPECT_NE(ev.back().message.find("unit code 1"), std::string::npos) << ev.back().message;
}

TEST(Session, PayloadLimitNeverGrowsAboveTheMachinesMaximum) {
  MachineConfig mc = TestMachineConfig(200);
  mc.max_payload = 64;
  Link link(TestHostConfig(), mc);
  link.Connect();
  EXPECT_EQ(link.host.payload_limit(), 64u);
  std::vector<Command> program = Program(600);
  link.Submit(program);
  link.RunUntilExecuted(program.size());
  link.ExpectExecuted(program);
  EXPECT_EQ(link.host.payload_limit(), 64u);
  for (const Frame& f : link.frames_to_machine) {
    auto parsed = Parse(f);
    if (parsed && parsed->first == FrameType::kData) {
      EXPECT_LE(parsed->second.second.size(), 64u);
    }
  }
}

TEST(Session, SelectiveAcknowledgementResendsOnlyTheLostFrame) {
  Link link(SmallFrameHostConfig(), TestMachineConfig(200));
  StreamWithTheSecondDataFrameLost(link);
  // Go-back-N would resend the lost frame and every frame behind it; the machine kept those.
  EXPECT_EQ(link.host.stats().retransmitted_frames, 1u);
  EXPECT_EQ(link.machine.stats().duplicates, 0u);
}

TEST(Session, OldMachineWithoutSelectiveAcknowledgementGetsGoBackN) {
  MachineConfig mc = TestMachineConfig(200);
  mc.minor = 0;  // a 1.0 machine: the host does not rely on it keeping frames beyond a gap
  Link link(SmallFrameHostConfig(), mc);
  StreamWithTheSecondDataFrameLost(link);
  EXPECT_GT(link.host.stats().retransmitted_frames, 1u);
}

// ---- Throughput under loss: frame size, loss detection, timeouts.

TEST(Session, FrameSizeFollowsTheObservedLossRate) {
  // Each byte of a DATA frame is lost with probability 1 %: the payload that carries the most
  // per byte sent is about 26 bytes (P(P + 9) = 9 / 0.01), well below the old floor of 32.
  Link link(TestHostConfig(), TestMachineConfig(400));
  link.Connect();
  std::mt19937 rng(5);
  link.to_machine = [&](Frame f) -> std::vector<Frame> {
    if (TypeOf(f) != FrameType::kData) return {f};
    std::bernoulli_distribution whole(std::pow(0.99, static_cast<double>(f.size())));
    if (!whole(rng)) return {};
    return {f};
  };
  std::vector<Command> program = Program(4000);
  link.Submit(program);
  double sum = 0;
  size_t samples = 0;
  for (int t = 0; t < 30000 && link.executed.size() < program.size(); ++t) {
    link.Tick(1ms);
    if (link.executed.size() > program.size() / 4) {
      sum += static_cast<double>(link.host.payload_limit());
      ++samples;
    }
  }
  link.ExpectExecuted(program);
  ASSERT_GT(samples, 0u);
  const double mean = sum / static_cast<double>(samples);
  EXPECT_GE(mean, 18.0);
  EXPECT_LE(mean, 31.0);
}

// A host connected to a 1.1 machine of `capacity` slots through a crafted HELLO_REPLY.
void ConnectByHand(HostSession& host, TimePoint now, uint16_t capacity = 200) {
  std::vector<uint8_t> out, reply;
  host.TakeOutbox(now, out);
  HelloReply r;
  r.nonce = TestHostConfig().nonce;
  r.capacity = capacity;
  r.max_payload = 240;
  AppendFrame(reply, FrameType::kHelloReply, 0, EncodePayload(r));
  host.OnBytes(reply, now);
  ASSERT_EQ(host.state(), HostState::kConnected);
}

// The first index of every DATA frame in `bytes`.
std::vector<uint16_t> DataFrameSeqs(const std::vector<uint8_t>& bytes) {
  std::vector<uint16_t> seqs;
  for (const Frame& f : SplitFrames(bytes)) {
    auto parsed = Parse(f);
    if (parsed && parsed->first == FrameType::kData) seqs.push_back(parsed->second.first);
  }
  return seqs;
}

// An ACK (NAK when `nak`) from an idle machine that received everything below `recv` and holds
// the runs `sack` beyond it.
std::vector<uint8_t> CreditFrame(uint16_t recv, std::vector<SackRange> sack, bool nak = false) {
  std::vector<uint8_t> out;
  CreditReport r{recv, recv, 200, MachineState::kIdle, std::move(sack)};
  AppendFrame(out, nak ? FrameType::kNak : FrameType::kAck, recv, EncodeAckPayload(r));
  return out;
}

// Six 12-byte roads: with a 32-byte limit, three DATA frames of two, at indices 0, 2 and 4,
// sent at `now`.
void SendThreeFrames(HostSession& host, TimePoint now) {
  for (int i = 0; i < 6; ++i) ASSERT_TRUE(host.Submit(Road{400, 1800, {{100000 + i, 100000}}}));
  std::vector<uint8_t> out;
  for (int k = 0; k < 3; ++k) host.TakeOutbox(now, out);  // one DATA frame per output
  ASSERT_EQ(DataFrameSeqs(out), (std::vector<uint16_t>{0, 2, 4}));
}

TEST(Session, AckReportingALaterFrameHeldResendsTheLostFrameAtOnce) {
  // The NAK for the gap was lost; an ACK reports the third frame held but not the second. The
  // line is FIFO, so the second is lost: it goes again at once, before any probe or timeout.
  HostSession host(SmallFrameHostConfig());
  TimePoint now{std::chrono::hours(1)};
  ConnectByHand(host, now);
  SendThreeFrames(host, now);
  now += 2ms;
  host.OnBytes(CreditFrame(2, {{4, 6}}), now);
  std::vector<uint8_t> out;
  host.TakeOutbox(now, out);
  EXPECT_EQ(DataFrameSeqs(out), (std::vector<uint16_t>{2}));
  EXPECT_EQ(host.stats().timeouts, 0u);
}

TEST(Session, TimeoutSparesAFrameResentWithinTheTimeout) {
  // The first frame is lost, NAKed after 5 ms and sent again. When the timeout of the
  // first transmission comes (50 ms), the resend has been out only 45 ms: it is not sent a
  // third time until its own timeout.
  HostSession host(SmallFrameHostConfig());
  TimePoint now{std::chrono::hours(1)};
  const TimePoint start = now;
  ConnectByHand(host, now);
  SendThreeFrames(host, now);
  now += 5ms;
  host.OnBytes(CreditFrame(0, {{2, 6}}, /*nak=*/true), now);
  std::vector<uint8_t> out;
  host.TakeOutbox(now, out);
  ASSERT_EQ(DataFrameSeqs(out), (std::vector<uint16_t>{0}));
  const TimePoint resent = now;
  now = start + TestHostConfig().rto_initial;
  if (host.NextDeadline() <= now) host.OnTimer(now);
  out.clear();
  host.TakeOutbox(now, out);
  EXPECT_TRUE(DataFrameSeqs(out).empty());
  EXPECT_EQ(host.stats().timeouts, 0u);
  now = resent + TestHostConfig().rto_initial;
  ASSERT_LE(host.NextDeadline(), now);
  host.OnTimer(now);
  out.clear();
  host.TakeOutbox(now, out);
  EXPECT_EQ(DataFrameSeqs(out), (std::vector<uint16_t>{0}));
  EXPECT_EQ(host.stats().timeouts, 1u);
}

}  // namespace
}  // namespace fdm::hwlink
