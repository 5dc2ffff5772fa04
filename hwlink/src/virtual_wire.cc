#include "fdm/hwlink/virtual_wire.h"

#include <algorithm>
#include <cassert>

namespace fdm::hwlink {

VirtualWire::VirtualWire(uint32_t baud, Duration latency) : baud_(baud), latency_(latency) {
  assert(baud > 0);
}

Duration VirtualWire::WireTime(uint64_t n) const {
  // 10 bits a byte; computed in nanoseconds from the byte count so rounding never accumulates.
  const uint64_t ns = (n * 10u * 1'000'000'000u + baud_ - 1) / baud_;
  return std::chrono::duration_cast<Duration>(std::chrono::nanoseconds(ns));
}

void VirtualWire::Send(std::span<const uint8_t> bytes, TimePoint now) {
  if (bytes.empty()) return;
  Chunk c;
  c.start = std::max(now, busy_until_);
  c.bytes.assign(bytes.begin(), bytes.end());
  busy_until_ = c.start + WireTime(bytes.size());
  bytes_sent_ += bytes.size();
  chunks_.push_back(std::move(c));
}

TimePoint VirtualWire::Arrival(const Chunk& c, size_t bytes) const {
  return c.start + WireTime(bytes) + latency_;
}

void VirtualWire::Deliver(TimePoint now, std::vector<uint8_t>& out) {
  while (!chunks_.empty()) {
    Chunk& c = chunks_.front();
    // Bytes of this chunk that have arrived: the largest k with Arrival(c, k) <= now.
    size_t lo = c.delivered, hi = c.bytes.size();
    while (lo < hi) {
      const size_t mid = (lo + hi + 1) / 2;
      if (Arrival(c, mid) <= now)
        lo = mid;
      else
        hi = mid - 1;
    }
    out.insert(out.end(), c.bytes.begin() + static_cast<long>(c.delivered),
               c.bytes.begin() + static_cast<long>(lo));
    c.delivered = lo;
    if (c.delivered < c.bytes.size()) return;
    chunks_.pop_front();
  }
}

TimePoint VirtualWire::NextArrival() const {
  if (chunks_.empty()) return kNever;
  const Chunk& c = chunks_.front();
  return Arrival(c, c.bytes.size());
}

}  // namespace fdm::hwlink
