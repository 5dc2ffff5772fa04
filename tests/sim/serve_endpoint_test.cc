// ServeEndpoint driven in virtual time, without a pty or threads: the pacing of what it reads.
#include <gtest/gtest.h>

#include "fdm/hwlink/host_session.h"
#include "fdm/sim/serve_endpoint.h"
#include "serve_test_host.h"

namespace fdm::sim {
namespace {

using hwlink::TimePoint;
using namespace std::chrono_literals;

// Runs the endpoint's timers until it writes something; the time it does, or kNever after 1 s.
TimePoint FirstOutput(ServeEndpoint& e, TimePoint from, std::vector<uint8_t>& out) {
  TimePoint now = from;
  while (now < from + 1s) {
    e.TakeOutbox(now, out);
    if (!out.empty()) return now;
    const TimePoint next = e.NextDeadline();
    if (next == hwlink::kNever) return hwlink::kNever;
    now = std::max(now, next);
    e.OnTimer(now);
  }
  return hwlink::kNever;
}

TEST(ServeEndpoint, AFrameIsAcknowledgedWhenItHasArrivedNotWhenTheWholeReadHas) {
  LinkSettings settings;
  settings.speed = std::numeric_limits<double>::infinity();
  settings.machine.capacity = 1024;
  const TimePoint t0 = hwlink::Clock::now();
  ServeEndpoint machine(settings, MachineModel::Fdm1600(), t0);
  hwlink::HostSession host;
  const std::vector<hwlink::Command> program = testing::MakeProgram(10, 20);
  for (const hwlink::Command& c : program) ASSERT_TRUE(host.Submit(c));
  // Handshake.
  std::vector<uint8_t> bytes;
  host.TakeOutbox(t0, bytes);
  machine.OnBytes(bytes, t0);
  bytes.clear();
  const TimePoint replied = FirstOutput(machine, t0, bytes);
  ASSERT_NE(replied, hwlink::kNever);
  host.OnBytes(bytes, replied);
  ASSERT_EQ(host.state(), hwlink::HostState::kConnected);
  // The host's whole window in one read, as a pty delivers it.
  bytes.clear();
  for (int i = 0; i < 16; ++i) host.TakeOutbox(replied, bytes);
  ASSERT_GT(bytes.size(), 1500u) << "several full frames";
  machine.OnBytes(bytes, replied);
  const hwlink::VirtualWire line(settings.baud);
  std::vector<uint8_t> answer;
  const TimePoint acked = FirstOutput(machine, replied, answer);
  ASSERT_NE(acked, hwlink::kNever);
  // The first frame (at most 249 bytes, escapes aside) is in after about 10 ms at 250000 baud,
  // and the read's last byte only after all of it: the ACK must come with the first frame.
  EXPECT_LT(acked - replied, line.WireTime(300) + line.WireTime(64) + line.WireTime(64));
  EXPECT_GT(line.WireTime(bytes.size()), 2 * (acked - replied));
}

}  // namespace
}  // namespace fdm::sim
