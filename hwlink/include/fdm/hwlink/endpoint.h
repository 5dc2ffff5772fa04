// LinkEndpoint: what a transport drives. Both sessions (host and machine) implement it, so one
// transport, a test harness or a virtual wire can carry either side. An endpoint has no clock,
// no locks and no I/O: it is fed bytes and the time, and hands out bytes and deadlines.
// Not thread-safe: call it from one thread at a time (the transport's callbacks, serialised on
// its strand).
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "fdm/hwlink/wire.h"

namespace fdm::hwlink {

class LinkEndpoint {
 public:
  virtual ~LinkEndpoint() = default;

  // Bytes arrived from the other side at `now` (any split; frames may straddle calls).
  virtual void OnBytes(std::span<const uint8_t> bytes, TimePoint now) = 0;
  // The deadline given by NextDeadline() has passed.
  virtual void OnTimer(TimePoint now) = 0;
  // Appends the next bytes to send to `out`: pending control frames and at most one DATA
  // frame. Call whenever the line can take more; nothing appended means nothing to send now.
  virtual void TakeOutbox(TimePoint now, std::vector<uint8_t>& out) = 0;
  // When OnTimer must be called next, or kNever.
  virtual TimePoint NextDeadline() const = 0;
  // The device was (re)opened: buffered partial frames are dropped and, on the host, the
  // handshake starts again.
  virtual void OnTransportUp(TimePoint now) = 0;
  // The device vanished: nothing can be sent until OnTransportUp.
  virtual void OnTransportDown(TimePoint now) = 0;
  // Counters and the last frames each way, for a post-mortem.
  virtual std::string DumpDiagnostics(TimePoint now) const = 0;
};

// Widens a 16-bit wire value to the 64-bit index nearest `reference` (within -32768..+32767).
// The result wraps below zero; callers check it against the range they expect.
constexpr uint64_t WidenIndex(uint64_t reference, uint16_t wire) {
  const auto delta =
      static_cast<int16_t>(static_cast<uint16_t>(wire - static_cast<uint16_t>(reference)));
  return reference + static_cast<uint64_t>(static_cast<int64_t>(delta));
}

// The low 16 bits of an index, as carried in SEQ.
constexpr uint16_t WireIndex(uint64_t index) { return static_cast<uint16_t>(index); }

}  // namespace fdm::hwlink
