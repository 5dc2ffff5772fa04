// Link diagnostics: counters (bytes, frames, retransmits, CRC failures, resyncs, RTT, credits)
// and the last 100 frames each way, dumpable as text when a fault happens. Owned by a session;
// not thread-safe (copy the stats out on the session's thread).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "fdm/hwlink/frame_codec.h"
#include "fdm/hwlink/wire.h"

namespace fdm::hwlink {

// Counters of one side of a link. Monotonic except the RTT figures and credits.
struct LinkStats {
  uint64_t bytes_tx = 0, bytes_rx = 0;
  uint64_t frames_tx = 0, frames_rx = 0;
  uint64_t data_frames_tx = 0;
  uint64_t commands_tx = 0;           // commands sent for the first time
  uint64_t payload_bytes_tx = 0;      // their encoded bytes
  uint64_t retransmitted_frames = 0;  // DATA frames thrown away by a rewind
  uint64_t retransmitted_commands = 0;
  uint64_t timeouts = 0, fast_retransmits = 0;
  uint64_t naks_tx = 0, naks_rx = 0;
  uint64_t crc_errors = 0, resyncs = 0, bytes_skipped = 0;
  uint64_t unknown_frames = 0;  // CRC-valid frames of a type this side does not take
  uint64_t duplicates = 0;      // DATA frames received again
  uint64_t out_of_order = 0;    // DATA frames after a gap
  uint64_t overflow_drops = 0;  // commands a machine dropped for lack of buffer space
  uint64_t link_losses = 0, handshakes = 0;
  uint64_t urgent_tx = 0, urgent_rx = 0;
  Duration srtt{0}, rttvar{0}, rto{0};
  bool rtt_valid = false;
  uint32_t credits = 0;  // free slots, as last reported
};

// One frame as logged: when, which way, what.
struct FrameRecord {
  TimePoint time{};
  FrameType type = FrameType::kData;
  uint16_t seq = 0;
  uint16_t payload_size = 0;
};

// The last kCapacity frames of one direction, oldest first.
class FrameLog {
 public:
  static constexpr size_t kCapacity = 100;
  void Add(const FrameRecord& r);
  std::vector<FrameRecord> Snapshot() const;
  size_t size() const { return count_ < kCapacity ? count_ : kCapacity; }

 private:
  std::array<FrameRecord, kCapacity> ring_{};
  size_t count_ = 0;  // frames ever added
};

// Counters plus both frame logs.
class Diagnostics {
 public:
  // Appends the frame to `out` (AppendFrame) and counts and logs it as sent.
  void SendFrame(TimePoint now, std::vector<uint8_t>& out, FrameType type, uint16_t seq,
                 std::span<const uint8_t> payload);
  void OnReceived(TimePoint now, FrameType type, uint16_t seq, size_t payload_size);

  // Counters, with the receive-side ones of `decoder` filled in (WithDecoderCounters), and the
  // logged frames as text; frame times are shown relative to `now`.
  std::string Dump(TimePoint now, const DecoderCounters& decoder, const std::string& title) const;

  LinkStats stats;
  FrameLog sent, received;
};

// `stats` with the receive-side counters of `decoder` (CRC errors, resyncs, bytes skipped)
// filled in: what a session reports as its own statistics.
LinkStats WithDecoderCounters(LinkStats stats, const DecoderCounters& decoder);

}  // namespace fdm::hwlink
