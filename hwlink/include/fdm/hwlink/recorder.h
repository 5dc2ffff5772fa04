// The link recorder: the exact byte stream of a session, both directions, with the time of each
// read or write, written to a file for golden tests and post-mortems; and the reader that loads
// such a file back. stream_decoder.h turns the bytes into readable frames and commands.
//
// File format: "FDMLREC1" then records of: direction (0 host to machine, 1 machine to host),
// microseconds since the previous record (varint), byte count (varint), the bytes.
//
// Thread-safety: a Recorder is used from one thread (the transport's); the reader is pure.
#pragma once

#include <cstdint>
#include <cstdio>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "fdm/common/result.h"
#include "fdm/hwlink/wire.h"

namespace fdm::hwlink {

enum class Direction : uint8_t { kHostToMachine = 0, kMachineToHost = 1 };

inline constexpr std::string_view kRecordingMagic = "FDMLREC1";

// One read or write of a recorded session.
struct RecordedChunk {
  Direction direction = Direction::kHostToMachine;
  Duration offset{0};  // since the first chunk
  std::vector<uint8_t> bytes;
};

class Recorder {
 public:
  // Records into memory only (contents() gives the file image).
  Recorder() = default;
  // Records into `path`, created or truncated. IoError names the path.
  static Result<std::unique_ptr<Recorder>> Open(const std::string& path);
  ~Recorder();
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  // Appends one chunk. File errors are remembered and returned by Flush().
  void Record(Direction direction, std::span<const uint8_t> bytes, TimePoint now);
  // Writes buffered records to the file; the first error since opening, if any.
  Status Flush();

  // The whole recording so far (memory recorders) or what is not yet flushed (file recorders).
  const std::string& contents() const { return buffer_; }

 private:
  std::string buffer_ = std::string(kRecordingMagic);
  std::FILE* file_ = nullptr;
  std::string path_;
  Status error_;
  bool started_ = false;
  TimePoint last_{};
};

// Parses a recording. DataError when the magic is wrong or a record is truncated (naming the
// record and its byte offset).
Result<std::vector<RecordedChunk>> ParseRecording(std::string_view file);

}  // namespace fdm::hwlink
