#include "fdm/hwlink/virtual_wire.h"

#include <gtest/gtest.h>

#include <vector>

namespace fdm::hwlink {
namespace {

using namespace std::chrono_literals;

TEST(VirtualWire, TenBitsPerByte) {
  VirtualWire w(115200);
  // 11520 bytes at 115200 baud, 10 bits each: exactly one second.
  EXPECT_EQ(w.WireTime(11520), Duration(std::chrono::seconds(1)));
  VirtualWire fast(250000);
  EXPECT_EQ(fast.WireTime(1), Duration(40us));
}

TEST(VirtualWire, BytesArriveAfterTheirWireTimeAndLatency) {
  VirtualWire w(250000, 1ms);
  const TimePoint t0{std::chrono::seconds(5)};
  std::vector<uint8_t> data(100, 0xAB);
  w.Send(data, t0);
  EXPECT_FALSE(w.Idle(t0 + 3999us));
  EXPECT_TRUE(w.Idle(t0 + 4ms));
  EXPECT_EQ(w.NextArrival(), t0 + 5ms);
  std::vector<uint8_t> got;
  w.Deliver(t0 + 1ms + 400us, got);  // ten bytes have arrived by then
  EXPECT_EQ(got.size(), 10u);
  w.Deliver(t0 + 5ms, got);
  EXPECT_EQ(got.size(), 100u);
  EXPECT_EQ(w.NextArrival(), kNever);
}

TEST(VirtualWire, SendsQueueBehindEachOther) {
  VirtualWire w(10000);  // 1 ms a byte
  const TimePoint t0{};
  std::vector<uint8_t> a = {1, 2}, b = {3};
  w.Send(a, t0);
  w.Send(b, t0);
  EXPECT_EQ(w.busy_until(), t0 + 3ms);
  std::vector<uint8_t> got;
  w.Deliver(t0 + 2ms, got);
  EXPECT_EQ(got, (std::vector<uint8_t>{1, 2}));
  w.Deliver(t0 + 3ms, got);
  EXPECT_EQ(got, (std::vector<uint8_t>{1, 2, 3}));
  EXPECT_EQ(w.bytes_sent(), 3u);
}

}  // namespace
}  // namespace fdm::hwlink
