// FrameCodec: the link's framing, pure. Encoding appends one frame (escaped) to a buffer;
// CheckFrame looks at the start of a buffer and says "a frame of n bytes", "need more bytes" or
// "skip n bytes to the next sync byte"; FrameDecoder keeps the bytes between reads and applies
// CheckFrame. Because sync bytes are escaped inside frames, a sync byte always starts a frame: a
// frame cut short by noise is abandoned at the next sync byte, never waited for.
// No I/O, no clock. A FrameDecoder is not thread-safe; the free functions are.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "fdm/hwlink/wire.h"

namespace fdm::hwlink {

// Appends SYNC LEN TYPE SEQ PAYLOAD CRC to `out`, escaped. Returns the bytes appended.
// REQUIRES: payload.size() <= kMaxPayload.
size_t AppendFrame(std::vector<uint8_t>& out, FrameType type, uint16_t seq,
                   std::span<const uint8_t> payload);

// What CheckFrame found at the start of a buffer.
struct FrameCheck {
  enum class Kind : uint8_t {
    kFrame,     // a whole, CRC-valid frame of `length` bytes
    kNeedMore,  // a plausible frame start; wait for more bytes
    kSkip,      // garbage: drop `length` bytes (up to the next sync byte, or all)
  };
  // kFrame: the frame's bytes on the wire (escaped); kSkip: bytes to drop.
  Kind kind;
  size_t length;
  bool crc_error;  // kSkip because a complete frame failed its CRC
};

// Examines the start of `buffer`. Never reads past its end. When a frame is found and
// `unescaped` is given, it receives LEN..CRC without escapes.
FrameCheck CheckFrame(std::span<const uint8_t> buffer, std::vector<uint8_t>* unescaped = nullptr);

// A frame held by a decoder. Valid until the next Feed() or Next() call.
struct FrameView {
  FrameType type;
  uint16_t seq;
  std::span<const uint8_t> payload;
  size_t wire_size;  // bytes the frame took on the wire, escapes included
};

// What a decoder threw away.
struct DecoderCounters {
  uint64_t frames = 0;         // CRC-valid frames returned
  uint64_t crc_errors = 0;     // complete frames with a wrong CRC
  uint64_t resyncs = 0;        // runs of bytes skipped to find the next sync byte (counted
                               // the same however the bytes were split between Feed calls)
  uint64_t bytes_skipped = 0;  // bytes dropped while resynchronising
};

// Splits a byte stream into frames, resynchronising after garbage by skipping to the next sync
// byte. The buffer never holds more than one maximal wire frame plus one read.
class FrameDecoder {
 public:
  // Appends received bytes.
  void Feed(std::span<const uint8_t> bytes);
  // The next complete frame, or nullopt when more bytes are needed.
  std::optional<FrameView> Next();
  // Drops buffered bytes (after a reconnect a partial frame is meaningless).
  void Reset();

  size_t buffered() const { return buffer_.size() - start_; }
  const DecoderCounters& counters() const { return counters_; }

 private:
  std::vector<uint8_t> buffer_;
  size_t start_ = 0;
  std::vector<uint8_t> frame_;  // the last frame returned, unescaped
  bool skip_open_ = false;      // the last skip reached the end of the bytes fed
  DecoderCounters counters_;
};

}  // namespace fdm::hwlink
