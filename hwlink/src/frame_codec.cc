#include "fdm/hwlink/frame_codec.h"

#include <algorithm>
#include <cassert>

#include "fdm/hwlink/byte_order.h"
#include "fdm/hwlink/crc32.h"

namespace fdm::hwlink {
namespace {

// Bytes from the start of `buffer` up to (not including) the next sync byte after position 0.
size_t DistanceToNextSync(std::span<const uint8_t> buffer) {
  auto it = std::find(buffer.begin() + 1, buffer.end(), kSync);
  return static_cast<size_t>(it - buffer.begin());
}

// Appends `b`, escaped when it is a sync or escape byte.
void PutEscaped(std::vector<uint8_t>& out, uint8_t b) {
  if (b == kSync || b == kEscape) {
    out.push_back(kEscape);
    out.push_back(b ^ kEscapeXor);
  } else {
    out.push_back(b);
  }
}

constexpr FrameCheck NeedMore() { return {FrameCheck::Kind::kNeedMore, 0, false}; }

}  // namespace

size_t AppendFrame(std::vector<uint8_t>& out, FrameType type, uint16_t seq,
                   std::span<const uint8_t> payload) {
  assert(payload.size() <= kMaxPayload);
  std::vector<uint8_t> plain;
  plain.reserve(kFrameOverhead + payload.size());
  plain.push_back(static_cast<uint8_t>(payload.size()));
  plain.push_back(static_cast<uint8_t>(type));
  PutLe(plain, seq, 2);
  plain.insert(plain.end(), payload.begin(), payload.end());
  PutLe(plain, Crc32(plain), 4);
  const size_t start = out.size();
  out.push_back(kSync);
  for (uint8_t b : plain) PutEscaped(out, b);
  return out.size() - start;
}

FrameCheck CheckFrame(std::span<const uint8_t> buffer, std::vector<uint8_t>* unescaped) {
  if (buffer.empty()) return NeedMore();
  if (buffer[0] != kSync) return {FrameCheck::Kind::kSkip, DistanceToNextSync(buffer), false};
  std::vector<uint8_t> local;
  std::vector<uint8_t>& plain = unescaped ? *unescaped : local;
  plain.clear();
  size_t i = 1;
  while (i < buffer.size()) {
    uint8_t b = buffer[i];
    // A sync byte inside a frame: the frame was cut short; the new one starts here.
    if (b == kSync) return {FrameCheck::Kind::kSkip, i, false};
    if (b == kEscape) {
      if (i + 1 >= buffer.size()) return NeedMore();
      if (buffer[i + 1] == kSync) return {FrameCheck::Kind::kSkip, i + 1, false};
      b = buffer[i + 1] ^ kEscapeXor;
      i += 2;
    } else {
      i += 1;
    }
    plain.push_back(b);
    // An impossible length means this sync byte was noise; no need to wait for more.
    if (plain.size() == 1 && plain[0] > kMaxPayload) {
      return {FrameCheck::Kind::kSkip, DistanceToNextSync(buffer), false};
    }
    if (plain.size() == kFrameOverhead - 1 + plain[0]) {
      const size_t body = plain.size() - kCrcSize;
      uint64_t stated = 0;
      ByteReader r(std::span<const uint8_t>(plain).subspan(body));
      (void)r.Le(kCrcSize, stated);
      if (Crc32(std::span<const uint8_t>(plain.data(), body)) != stated) {
        return {FrameCheck::Kind::kSkip, DistanceToNextSync(buffer), true};
      }
      return {FrameCheck::Kind::kFrame, i, false};
    }
  }
  return NeedMore();
}

void FrameDecoder::Feed(std::span<const uint8_t> bytes) {
  // Compact lazily so that the common case appends without moving bytes.
  if (start_ > 0 && start_ >= buffer_.size() / 2) {
    buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(start_));
    start_ = 0;
  }
  buffer_.insert(buffer_.end(), bytes.begin(), bytes.end());
}

std::optional<FrameView> FrameDecoder::Next() {
  for (;;) {
    std::span<const uint8_t> rest(buffer_.data() + start_, buffer_.size() - start_);
    FrameCheck check = CheckFrame(rest, &frame_);
    if (check.kind == FrameCheck::Kind::kNeedMore) return std::nullopt;
    start_ += check.length;
    if (check.kind == FrameCheck::Kind::kSkip) {
      // Garbage that ran to the end of the last bytes and goes on in these is one run.
      const bool continued = skip_open_ && rest[0] != kSync;
      skip_open_ = check.length == rest.size();
      counters_.crc_errors += check.crc_error ? 1 : 0;
      counters_.resyncs += continued ? 0 : 1;
      counters_.bytes_skipped += check.length;
      continue;
    }
    skip_open_ = false;
    counters_.frames += 1;
    FrameView view;
    view.type = static_cast<FrameType>(frame_[1]);
    view.seq = static_cast<uint16_t>(frame_[2] | (frame_[3] << 8));
    view.payload = std::span<const uint8_t>(frame_).subspan(kHeaderSize - 1, frame_[0]);
    view.wire_size = check.length;
    return view;
  }
}

void FrameDecoder::Reset() {
  buffer_.clear();
  start_ = 0;
  skip_open_ = false;
}

}  // namespace fdm::hwlink
