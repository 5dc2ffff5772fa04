// The link recorder: the exact byte stream of a session, both directions, with the time of each
// read or write, written to a file for golden tests and post-mortems; and the parser that reads
// such a file back as it streams. stream_decoder.h turns the bytes into readable frames and
// commands.
//
// File format: "FDMLREC1" then records of: direction (0 host to machine, 1 machine to host),
// microseconds since the previous record (varint), byte count (varint, at least 1), the bytes.
// A recorder killed mid-write leaves a file cut inside its last record; everything before the
// cut is intact and RecordingParser hands it on before it reports the cut.
//
// Thread-safety: a Recorder is used by one thread at a time (the transport's callbacks); a
// RecordingParser too; ParseRecording is pure.
#pragma once

#include <cstdint>
#include <cstdio>
#include <memory>
#include <optional>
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

  // Appends one chunk (nothing when `bytes` is empty). File errors are remembered and returned
  // by Flush().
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

// Some bytes of one record. A record's bytes may come in several pieces (as the file is read),
// each carrying the record's direction and time.
struct RecordPiece {
  Direction direction = Direction::kHostToMachine;
  Duration offset{0};              // the record's time, since the first record
  std::span<const uint8_t> bytes;  // valid until the next Feed()
  uint64_t record = 0;             // the record's number, from 1
  bool record_complete = false;    // these are the record's last bytes
};

// Reads a recording in pieces of any size, with memory independent of the file's size (a few
// bytes of a record header carried between pieces): record bytes are handed on as they arrive,
// so a record cut short still yields the bytes before the cut.
//
//   RecordingParser p;
//   for each block read: p.Feed(block); while (auto piece = p.Next()) use(*piece);
//                        if (!p.error().ok()) break;
//   Status end = p.Finish();
class RecordingParser {
 public:
  // The next bytes of the file. They must stay valid until Next() returns nullopt.
  // REQUIRES: Next() returned nullopt since the last Feed().
  void Feed(std::span<const uint8_t> bytes);
  // The next piece of record bytes, or nullopt when the bytes fed are used up or parsing
  // stopped (error() says why; nothing more is returned after that).
  std::optional<RecordPiece> Next();
  // DataError naming the byte offset once the file proved not to be a recording or a record
  // is malformed (direction not 0 or 1, a varint over 64 bits, an empty record); Ok otherwise.
  const Status& error() const { return error_; }
  // At the end of the input: Ok when the file ends after a whole record; else error(), or a
  // DataError saying where the file was cut (the record, its byte offset, how much of it is
  // there, the time of the last whole record).
  Status Finish() const;

  uint64_t offset() const { return offset_; }                // bytes of the file consumed
  uint64_t whole_records() const { return records_; }        // records read to their end
  Duration last_record_time() const { return last_whole_; }  // the last whole record's time

 private:
  // Parses a record header at the start of header_; false while more bytes are needed.
  bool ParseHeader(size_t& used);
  Status Describe(const std::string& what) const;

  std::span<const uint8_t> input_;
  size_t pos_ = 0;       // in input_
  uint64_t offset_ = 0;  // file offset of input_[pos_]
  bool magic_done_ = false;
  std::vector<uint8_t> header_;  // a record header (or the magic) split across Feed() calls
  uint64_t record_start_ = 0;    // file offset of the current record
  uint64_t remaining_ = 0;       // bytes of the current record still to come
  uint64_t declared_ = 0;        // the current record's byte count
  bool in_record_ = false;
  Direction direction_ = Direction::kHostToMachine;
  Duration time_{0};
  Duration last_whole_{0};
  uint64_t records_ = 0;
  Status error_;
};

// Parses a whole recording held in memory (tests, small files). DataError as Finish() reports
// it when the recording is malformed or cut.
Result<std::vector<RecordedChunk>> ParseRecording(std::string_view file);

// "1.234567 s": a recording time for messages.
std::string FormatRecordingTime(Duration d);

}  // namespace fdm::hwlink
