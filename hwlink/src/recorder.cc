#include "fdm/hwlink/recorder.h"

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "fdm/hwlink/byte_order.h"

namespace fdm::hwlink {
namespace {

constexpr size_t kFlushThreshold = 64 * 1024;

// Appends a varint to a string buffer.
void PutVarint(std::string& out, uint64_t v) {
  std::vector<uint8_t> tmp;
  fdm::hwlink::PutVarint(tmp, v);
  out.append(reinterpret_cast<const char*>(tmp.data()), tmp.size());
}

}  // namespace

Result<std::unique_ptr<Recorder>> Recorder::Open(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return Status::IoError(path + ": " + std::strerror(errno));
  auto r = std::make_unique<Recorder>();
  r->file_ = f;
  r->path_ = path;
  return r;
}

Recorder::~Recorder() {
  if (file_) {
    (void)Flush();
    std::fclose(file_);
  }
}

void Recorder::Record(Direction direction, std::span<const uint8_t> bytes, TimePoint now) {
  if (bytes.empty()) return;
  const Duration delta = started_ && now > last_ ? now - last_ : Duration{0};
  started_ = true;
  last_ = std::max(now, last_);
  buffer_.push_back(static_cast<char>(direction));
  PutVarint(buffer_, static_cast<uint64_t>(
                         std::chrono::duration_cast<std::chrono::microseconds>(delta).count()));
  PutVarint(buffer_, bytes.size());
  buffer_.append(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  if (file_ && buffer_.size() >= kFlushThreshold) (void)Flush();
}

Status Recorder::Flush() {
  if (!file_) return error_;
  if (!buffer_.empty() && error_.ok()) {
    if (std::fwrite(buffer_.data(), 1, buffer_.size(), file_) != buffer_.size() ||
        std::fflush(file_) != 0) {
      error_ = Status::IoError(path_ + ": " + std::strerror(errno));
    }
  }
  buffer_.clear();
  return error_;
}

Result<std::vector<RecordedChunk>> ParseRecording(std::string_view file) {
  if (file.substr(0, kRecordingMagic.size()) != kRecordingMagic) {
    return Status::DataError("not a link recording (it does not start with \"FDMLREC1\")");
  }
  std::span<const uint8_t> bytes(reinterpret_cast<const uint8_t*>(file.data()), file.size());
  ByteReader r(bytes.subspan(kRecordingMagic.size()));
  std::vector<RecordedChunk> chunks;
  Duration t{0};
  while (r.remaining() > 0) {
    const size_t at = kRecordingMagic.size() + r.position();
    uint8_t dir = 0;
    uint64_t us = 0, n = 0;
    std::string_view data;
    if (!r.U8(dir) || dir > 1 || !r.Varint(us) || !r.Varint(n) || n > r.remaining() ||
        !r.Text(static_cast<size_t>(n), data)) {
      return Status::DataError("record " + std::to_string(chunks.size() + 1) + " at byte " +
                               std::to_string(at) + " is truncated or malformed");
    }
    // Saturate absurd gaps so that a damaged file cannot overflow the clock.
    constexpr uint64_t kMaxUs = UINT64_C(1) << 50;
    t += std::chrono::microseconds(static_cast<int64_t>(std::min(us, kMaxUs)));
    t = std::min<Duration>(t, std::chrono::microseconds(static_cast<int64_t>(kMaxUs)));
    RecordedChunk c;
    c.direction = static_cast<Direction>(dir);
    c.offset = t;
    c.bytes.assign(data.begin(), data.end());
    chunks.push_back(std::move(c));
  }
  return chunks;
}

}  // namespace fdm::hwlink
