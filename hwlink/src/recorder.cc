#include "fdm/hwlink/recorder.h"

#include <fmt/format.h>

#include <algorithm>
#include <cassert>
#include <cerrno>
#include <cstring>

namespace fdm::hwlink {
namespace {

constexpr size_t kFlushThreshold = 64 * 1024;
// Direction byte, then two varints of at most 10 bytes each.
constexpr size_t kMaxRecordHeader = 1 + 10 + 10;
// Absurd gaps saturate so that a damaged file cannot overflow the clock.
constexpr uint64_t kMaxGapUs = uint64_t{1} << 50;

// Appends a varint to a string buffer.
void PutVarint(std::string& out, uint64_t v) {
  while (v >= 0x80) {
    out.push_back(static_cast<char>(v | 0x80));
    v >>= 7;
  }
  out.push_back(static_cast<char>(v));
}

enum class VarintRead : uint8_t { kDone, kNeedMore, kTooLong };

// Reads an unsigned LEB128 varint of at most 64 bits at `pos`, telling a varint cut short by
// the end of `bytes` from one that is too long.
VarintRead ReadVarint(std::span<const uint8_t> bytes, size_t& pos, uint64_t& v) {
  v = 0;
  for (int shift = 0; shift < 70; shift += 7) {
    if (pos >= bytes.size()) return VarintRead::kNeedMore;
    const uint8_t b = bytes[pos++];
    if (shift == 63 && b > 1) return VarintRead::kTooLong;
    v |= static_cast<uint64_t>(b & 0x7F) << shift;
    if ((b & 0x80) == 0) return VarintRead::kDone;
  }
  return VarintRead::kTooLong;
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

std::string FormatRecordingTime(Duration d) {
  const auto us = std::chrono::duration_cast<std::chrono::microseconds>(d).count();
  return fmt::format("{}.{:06d} s", us / 1'000'000, us % 1'000'000);
}

void RecordingParser::Feed(std::span<const uint8_t> bytes) {
  assert(pos_ == input_.size() && "RecordingParser::Feed before the last bytes were used up");
  input_ = bytes;
  pos_ = 0;
}

std::optional<RecordPiece> RecordingParser::Next() {
  while (error_.ok() && pos_ < input_.size()) {
    const size_t available = input_.size() - pos_;
    if (!magic_done_) {
      const size_t take = std::min(kRecordingMagic.size() - header_.size(), available);
      header_.insert(header_.end(), input_.begin() + static_cast<std::ptrdiff_t>(pos_),
                     input_.begin() + static_cast<std::ptrdiff_t>(pos_ + take));
      pos_ += take;
      offset_ += take;
      if (!std::equal(header_.begin(), header_.end(), kRecordingMagic.begin())) {
        error_ = Status::DataError("not a link recording (it does not start with \"FDMLREC1\")");
      } else if (header_.size() == kRecordingMagic.size()) {
        magic_done_ = true;
        header_.clear();
      }
      continue;
    }
    if (!in_record_) {
      if (header_.empty()) record_start_ = offset_;
      const size_t before = header_.size();
      const size_t take = std::min(kMaxRecordHeader - before, available);
      header_.insert(header_.end(), input_.begin() + static_cast<std::ptrdiff_t>(pos_),
                     input_.begin() + static_cast<std::ptrdiff_t>(pos_ + take));
      size_t used = 0;
      if (!ParseHeader(used)) {
        if (error_.ok()) {  // the header goes on in the next bytes fed
          pos_ += take;
          offset_ += take;
        }
        continue;
      }
      pos_ += used - before;
      offset_ += used - before;
      header_.clear();
      in_record_ = true;
      continue;
    }
    const size_t n = static_cast<size_t>(std::min<uint64_t>(remaining_, available));
    RecordPiece piece{direction_, time_, input_.subspan(pos_, n), records_ + 1, n == remaining_};
    pos_ += n;
    offset_ += n;
    remaining_ -= n;
    if (remaining_ == 0) {
      in_record_ = false;
      ++records_;
      last_whole_ = time_;
    }
    return piece;
  }
  return std::nullopt;
}

bool RecordingParser::ParseHeader(size_t& used) {
  const std::span<const uint8_t> h(header_);
  if (h[0] > 1) {
    error_ = Describe(fmt::format(
        "record {} at byte {} is malformed: its direction byte is 0x{:02x}, not 0 (host to "
        "machine) or 1 (machine to host)",
        records_ + 1, record_start_, h[0]));
    return false;
  }
  size_t pos = 1;
  uint64_t us = 0, n = 0;
  VarintRead read = ReadVarint(h, pos, us);
  if (read == VarintRead::kDone) read = ReadVarint(h, pos, n);
  if (read == VarintRead::kNeedMore) return false;
  if (read == VarintRead::kTooLong) {
    error_ = Describe(fmt::format(
        "record {} at byte {} is malformed: its time or byte count is longer than 64 bits",
        records_ + 1, record_start_));
    return false;
  }
  if (n == 0) {
    error_ = Describe(fmt::format(
        "record {} at byte {} is malformed: it holds no bytes (a recorder never writes an "
        "empty record)",
        records_ + 1, record_start_));
    return false;
  }
  used = pos;
  direction_ = static_cast<Direction>(h[0]);
  time_ += std::chrono::microseconds(static_cast<int64_t>(std::min(us, kMaxGapUs)));
  time_ = std::min<Duration>(time_, std::chrono::microseconds(static_cast<int64_t>(kMaxGapUs)));
  declared_ = remaining_ = n;
  return true;
}

Status RecordingParser::Describe(const std::string& what) const {
  const std::string whole = records_ == 0
                                ? "no record before it is whole"
                                : fmt::format("the last whole record, number {}, is at {}",
                                              records_, FormatRecordingTime(last_whole_));
  return Status::DataError(what + "; " + whole);
}

Status RecordingParser::Finish() const {
  FDM_RETURN_IF_ERROR(error_);
  if (!magic_done_) {
    return Status::DataError(
        offset_ == 0 ? std::string("the file is empty, not a link recording")
                     : fmt::format("not a link recording: the file ends after {} bytes, inside "
                                   "the \"FDMLREC1\" header",
                                   offset_));
  }
  if (in_record_) {
    return Describe(fmt::format(
        "the recording is cut short: record {} at byte {} declares {} bytes, but the file ends "
        "{} bytes into them, at byte {}",
        records_ + 1, record_start_, declared_, declared_ - remaining_, offset_));
  }
  if (!header_.empty()) {
    return Describe(fmt::format(
        "the recording is cut short: the file ends at byte {}, inside the header of record {} "
        "at byte {}",
        offset_, records_ + 1, record_start_));
  }
  return Status::Ok();
}

Result<std::vector<RecordedChunk>> ParseRecording(std::string_view file) {
  RecordingParser parser;
  parser.Feed({reinterpret_cast<const uint8_t*>(file.data()), file.size()});
  std::vector<RecordedChunk> chunks;
  uint64_t record = 0;
  while (std::optional<RecordPiece> piece = parser.Next()) {
    if (piece->record != record) {
      record = piece->record;
      chunks.push_back({piece->direction, piece->offset, {}});
    }
    chunks.back().bytes.insert(chunks.back().bytes.end(), piece->bytes.begin(), piece->bytes.end());
  }
  FDM_RETURN_IF_ERROR(parser.Finish());
  return chunks;
}

}  // namespace fdm::hwlink
