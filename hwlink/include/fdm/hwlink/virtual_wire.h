// VirtualWire: one direction of a serial line in virtual time. Bytes take 10 bit times each
// (start bit, 8 data bits, stop bit) at the baud rate and arrive `latency` after their last bit
// (a USB adapter's polling delay). Pure: time is an input. Benchmarks, tests and the simulator
// pace links with it, since a pty ignores the baud rate. Not thread-safe.
#pragma once

#include <cstdint>
#include <deque>
#include <span>
#include <vector>

#include "fdm/hwlink/wire.h"

namespace fdm::hwlink {

class VirtualWire {
 public:
  // REQUIRES: baud > 0.
  explicit VirtualWire(uint32_t baud, Duration latency = Duration{0});

  // The time `n` bytes take on the line, exactly (no accumulated rounding).
  Duration WireTime(uint64_t n) const;
  // True when everything given to Send has left the transmitter by `now`.
  bool Idle(TimePoint now) const { return now >= busy_until_; }
  TimePoint busy_until() const { return busy_until_; }
  // Transmits `bytes` from max(now, busy_until()).
  void Send(std::span<const uint8_t> bytes, TimePoint now);
  // Appends to `out` every byte that has arrived by `now`, in order.
  void Deliver(TimePoint now, std::vector<uint8_t>& out);
  // When the oldest undelivered chunk has fully arrived, or kNever.
  TimePoint NextArrival() const;
  uint64_t bytes_sent() const { return bytes_sent_; }

 private:
  struct Chunk {
    TimePoint start;  // first bit on the line
    std::vector<uint8_t> bytes;
    size_t delivered = 0;
  };
  TimePoint Arrival(const Chunk& c, size_t bytes) const;

  uint32_t baud_;
  Duration latency_;
  TimePoint busy_until_{};
  std::deque<Chunk> chunks_;
  uint64_t bytes_sent_ = 0;
};

}  // namespace fdm::hwlink
