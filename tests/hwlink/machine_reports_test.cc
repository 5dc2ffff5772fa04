// Protocol 1.2: the plate sensor's state in PONG and the machine's numbered reports (roads it
// measured), read by the host through PING in number order, each once, across lost frames,
// link losses and a machine that dropped reports before they were read; and interworking with
// 1.1 peers, which neither send nor ask for any of it.
#include <gtest/gtest.h>

#include <deque>
#include <random>
#include <vector>

#include "fdm/hwlink/host_session.h"
#include "fdm/hwlink/machine_session.h"
#include "fdm/hwlink/messages.h"
#include "session_link.h"

namespace fdm::hwlink {
namespace {

using namespace std::chrono_literals;
using namespace link_test;

MeasuredRoad Road(uint64_t index) {
  return {index, 254 + static_cast<uint32_t>(index),     127, 500,
          2400,  static_cast<uint16_t>(480 + index % 40)};
}

std::vector<MachineReport> Reports(std::vector<HostEvent> events) {
  std::vector<MachineReport> out;
  for (const HostEvent& e : events) {
    if (e.kind == HostEvent::Kind::kReport) out.push_back(e.report);
  }
  return out;
}

// Ticks the link until the host waits for report `end` (at most `limit`); the host's events.
std::vector<HostEvent> ReadUntil(Link& link, uint32_t end, Duration limit = 10s) {
  std::vector<HostEvent> events;
  for (Duration t{0}; t < limit && link.host.report_next() != end; t += 1ms) {
    link.Tick(1ms);
    for (HostEvent& e : link.host.TakeEvents()) events.push_back(std::move(e));
  }
  return events;
}

TEST(MachineReports, PayloadsRoundTrip) {
  const CreditReport credit{7, 3, 60, MachineState::kRunning, {}};
  for (const std::vector<SackRange>& sack :
       {std::vector<SackRange>{}, std::vector<SackRange>{{9, 12}, {20, 25}}}) {
    CreditReport c = credit;
    c.sack = sack;
    const PongStatus status{PlateState::kOccupied, 5, 17};
    std::vector<uint8_t> bytes = EncodePongPayload(c, status);
    CreditReport got;
    std::optional<PongStatus> got_status;
    ASSERT_TRUE(DecodePongPayload(bytes, got, &got_status));
    EXPECT_EQ(got, c);
    ASSERT_TRUE(got_status.has_value());
    EXPECT_EQ(*got_status, status);
    // A 1.1 decoder reads the same credits and ignores the status.
    CreditReport old;
    ASSERT_TRUE(DecodePongPayload(bytes, old));
    EXPECT_EQ(old, c);
  }
  // A PONG without a status (1.1) decodes with none.
  CreditReport got;
  std::optional<PongStatus> status = PongStatus{};
  ASSERT_TRUE(DecodePongPayload(EncodePongPayload(credit), got, &status));
  EXPECT_FALSE(status.has_value());

  PingRequest ping{42};
  PingRequest ping_got;
  ASSERT_TRUE(DecodePayload(EncodePayload(ping), ping_got));
  EXPECT_EQ(ping_got, ping);
  EXPECT_TRUE(EncodePayload(PingRequest{}).empty());
  ASSERT_TRUE(DecodePayload(std::vector<uint8_t>{}, ping_got));
  EXPECT_FALSE(ping_got.report_next.has_value());

  MachineReport report{9, static_cast<uint8_t>(ReportKind::kRoadMeasured), Road(1234)};
  MachineReport report_got;
  ASSERT_TRUE(DecodePayload(EncodePayload(report), report_got));
  EXPECT_EQ(report_got, report);
  // Cut short, it is malformed; an unknown kind keeps its number.
  std::vector<uint8_t> bytes = EncodePayload(report);
  bytes.pop_back();
  EXPECT_FALSE(DecodePayload(bytes, report_got));
  ASSERT_TRUE(DecodePayload(std::vector<uint8_t>{3, 0, 0, 0, 99, 1, 2}, report_got));
  EXPECT_EQ(report_got.number, 3u);
  EXPECT_EQ(report_got.kind, 99);

  HelloReply reply;
  reply.machine_id = "M";
  reply.reports_end = 77;
  HelloReply reply_got;
  ASSERT_TRUE(DecodePayload(EncodePayload(reply), reply_got));
  EXPECT_EQ(reply_got, reply);
}

TEST(MachineReports, APlateStateOfALaterVersionIsUnknownAndThePongStillCounts) {
  std::vector<uint8_t> bytes =
      EncodePongPayload({1, 1, 4, MachineState::kIdle, {}}, PongStatus{PlateState::kClear, 0, 3});
  bytes[bytes.size() - 9] = 7;  // the plate byte
  CreditReport got;
  std::optional<PongStatus> status;
  ASSERT_TRUE(DecodePongPayload(bytes, got, &status));
  ASSERT_TRUE(status.has_value());
  EXPECT_EQ(status->plate, PlateState::kUnknown);
  EXPECT_EQ(status->reports_end, 3u);
  EXPECT_EQ(got.free, 4);
}

TEST(MachineReports, StatusWithBeginAboveEndIsMalformed) {
  std::vector<uint8_t> bytes =
      EncodePongPayload({1, 1, 4, MachineState::kIdle, {}}, PongStatus{PlateState::kClear, 9, 4});
  CreditReport got;
  std::optional<PongStatus> status;
  EXPECT_FALSE(DecodePongPayload(bytes, got, &status));
}

TEST(MachineReports, EveryReportArrivesOnceInOrder) {
  Link link;
  link.Connect();
  ASSERT_EQ(link.host.report_next(), std::optional<uint32_t>(0));
  const std::vector<Command> program = Program(200);
  link.auto_execute = false;
  link.Submit(program);
  std::vector<HostEvent> events;
  size_t roads = 0;
  for (int ms = 0; ms < 20000 && link.executed.size() < program.size(); ++ms) {
    while (link.machine.CanExecute()) {
      if (std::holds_alternative<hwlink::Road>(link.machine.Front())) {
        link.machine.AddMeasuredRoad(Road(link.machine.exec_next()));
        ++roads;
      }
      link.executed.push_back({link.machine.exec_next(), link.machine.Front()});
      link.machine.PopExecuted(link.now);
    }
    link.Tick(1ms);
    for (HostEvent& e : link.host.TakeEvents()) events.push_back(std::move(e));
  }
  link.ExpectExecuted(program);
  // The reports keep arriving after the program, a PONG's worth at a time.
  for (int ms = 0; ms < 10000 && !link.host.ReportsInBelow(program.size()); ++ms) {
    link.Tick(1ms);
    for (HostEvent& e : link.host.TakeEvents()) events.push_back(std::move(e));
  }
  ASSERT_GT(roads, 50u);
  EXPECT_TRUE(link.host.ReportsInBelow(program.size()));
  std::vector<MachineReport> got = Reports(events);
  ASSERT_EQ(got.size(), roads);
  uint64_t last_index = 0;
  for (size_t k = 0; k < got.size(); ++k) {
    EXPECT_EQ(got[k].number, k);
    EXPECT_EQ(got[k].road, Road(got[k].road.index));
    EXPECT_TRUE(std::holds_alternative<hwlink::Road>(program[got[k].road.index]));
    if (k > 0) {
      EXPECT_GT(got[k].road.index, last_index);
    }
    last_index = got[k].road.index;
  }
}

TEST(MachineReports, LostReportFramesAreAskedForAgain) {
  Link link;
  int n = 0;
  std::mt19937 rng(11);
  link.to_host = Dropping(FrameType::kReport, [&n, &rng] { return ++n, rng() % 3 == 0; });
  link.Connect();
  for (uint64_t i = 0; i < 60; ++i) link.machine.AddMeasuredRoad(Road(i));
  const std::vector<HostEvent> events = ReadUntil(link, 60);
  EXPECT_GT(n, 60);  // some were dropped and sent again
  std::vector<MachineReport> got = Reports(events);
  ASSERT_EQ(got.size(), 60u);
  for (size_t k = 0; k < got.size(); ++k) EXPECT_EQ(got[k].road, Road(k));
}

TEST(MachineReports, AHostStillReadingABurstIsSentNothingMoreUntilItCatchesUp) {
  Link link;
  // A slow line for reports: one REPORT frame arrives every 20 ms (a burst of 32 takes 640 ms,
  // over six heartbeats), in order.
  size_t offered = 0;
  std::deque<Frame> line;
  link.to_host = [&](Frame f) -> std::vector<Frame> {
    if (TypeOf(f) != FrameType::kReport) return {f};
    ++offered;
    line.push_back(std::move(f));
    return {};
  };
  link.Connect();
  for (uint64_t i = 0; i < 100; ++i) link.machine.AddMeasuredRoad(Road(i));
  std::vector<HostEvent> events;
  for (int ms = 0; ms < 20000 && link.host.report_next() != 100u; ++ms) {
    if (ms % 20 == 0 && !line.empty()) {
      link.host.OnBytes(line.front(), link.now);
      line.pop_front();
    }
    link.Tick(1ms);
    for (HostEvent& e : link.host.TakeEvents()) events.push_back(std::move(e));
  }
  const std::vector<MachineReport> got = Reports(events);
  ASSERT_EQ(got.size(), 100u);
  for (size_t k = 0; k < got.size(); ++k) EXPECT_EQ(got[k].number, k);
  // Each report went on the line about once, not a burst for every PING.
  EXPECT_LT(offered, 140u);
}

TEST(MachineReports, ReportsDroppedByTheMachineAreNamed) {
  MachineConfig mc = TestMachineConfig();
  mc.report_capacity = 8;
  Link link(TestHostConfig(), mc);
  link.Connect();
  for (uint64_t i = 0; i < 20; ++i) link.machine.AddMeasuredRoad(Road(i));
  const std::vector<HostEvent> events = ReadUntil(link, 20, 2s);
  std::vector<HostEvent> lost;
  for (const HostEvent& e : events) {
    if (e.kind == HostEvent::Kind::kReportsLost) lost.push_back(e);
  }
  ASSERT_EQ(lost.size(), 1u);
  EXPECT_EQ(lost[0].message, "the machine dropped reports 0 to 11 before this host read them");
  std::vector<MachineReport> got = Reports(events);
  ASSERT_EQ(got.size(), 8u);
  EXPECT_EQ(got.front().number, 12u);
  EXPECT_EQ(got.back().number, 19u);
}

TEST(MachineReports, AHostReadsFromTheMachinesNextNumberAtItsFirstHandshake) {
  Link link;
  for (uint64_t i = 0; i < 5; ++i) link.machine.AddMeasuredRoad(Road(i));
  link.Connect();
  EXPECT_EQ(link.host.report_next(), std::optional<uint32_t>(5));
  link.machine.AddMeasuredRoad(Road(5));
  link.Run(300ms);
  std::vector<MachineReport> got = Reports(link.host.TakeEvents());
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].number, 5u);
}

TEST(MachineReports, ReadingGoesOnAcrossALinkLoss) {
  Link link;
  bool cut = false;
  link.to_host = CutWhile(cut);
  link.to_machine = CutWhile(cut);
  link.Connect();
  link.machine.AddMeasuredRoad(Road(0));
  link.Run(300ms);
  cut = true;
  for (uint64_t i = 1; i < 30; ++i) link.machine.AddMeasuredRoad(Road(i));
  link.Run(1500ms);  // longer than the link timeout: the host handshakes again
  cut = false;
  link.Run(3s);
  std::vector<MachineReport> got = Reports(link.host.TakeEvents());
  ASSERT_EQ(got.size(), 30u);
  for (size_t k = 0; k < got.size(); ++k) EXPECT_EQ(got[k].number, k);
  EXPECT_GE(link.host.stats().handshakes, 2u);
}

TEST(MachineReports, ThePlateIsReportedWhenItChanges) {
  Link link;
  link.Connect();
  link.Run(150ms);
  std::vector<HostEvent> plate = link.HostEvents(HostEvent::Kind::kPlate);
  ASSERT_EQ(plate.size(), 1u);  // the first status says where it stands
  EXPECT_EQ(plate[0].plate, PlateState::kUnknown);
  link.machine.SetPlate(PlateState::kOccupied);
  link.Run(500ms);
  plate = link.HostEvents(HostEvent::Kind::kPlate);
  ASSERT_EQ(plate.size(), 1u);
  EXPECT_EQ(plate[0].plate, PlateState::kOccupied);
  EXPECT_EQ(link.host.plate(), PlateState::kOccupied);
  link.machine.SetPlate(PlateState::kClear);
  link.Run(500ms);
  plate = link.HostEvents(HostEvent::Kind::kPlate);
  ASSERT_EQ(plate.size(), 1u);
  EXPECT_EQ(plate[0].plate, PlateState::kClear);
}

TEST(MachineReports, A11MachineSendsNoneAndStreamsAsBefore) {
  MachineConfig mc = TestMachineConfig();
  mc.minor = 1;
  Link link(TestHostConfig(), mc);
  link.Connect();
  link.machine.AddMeasuredRoad(Road(0));
  link.machine.SetPlate(PlateState::kClear);
  const std::vector<Command> program = Program(100);
  link.StreamAndExpectExecuted(program);
  link.Run(500ms);
  EXPECT_FALSE(link.host.report_next().has_value());
  EXPECT_TRUE(link.HostEvents(HostEvent::Kind::kPlate).empty());
  EXPECT_EQ(Count(link.frames_to_host, FrameType::kReport), 0u);
  EXPECT_FALSE(link.host.ReportsInBelow(0));
}

TEST(MachineReports, A11HostIsSentNoReports) {
  HostConfig hc = TestHostConfig();
  hc.minor = 1;
  Link link(hc, TestMachineConfig());
  link.Connect();
  for (uint64_t i = 0; i < 10; ++i) link.machine.AddMeasuredRoad(Road(i));
  const std::vector<Command> program = Program(100);
  link.StreamAndExpectExecuted(program);
  link.Run(500ms);
  EXPECT_EQ(Count(link.frames_to_host, FrameType::kReport), 0u);
  EXPECT_FALSE(link.host.report_next().has_value());
  EXPECT_TRUE(link.HostEvents(HostEvent::Kind::kPlate).empty());
}

}  // namespace
}  // namespace fdm::hwlink
