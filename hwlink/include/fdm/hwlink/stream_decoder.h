// Turns recorded link bytes back into readable frames and commands (`fdmctl link decode`):
// each direction is split into frames by its own FrameDecoder, wire sequence numbers are widened
// to absolute command indices the way the sessions do, and every DATA frame lists its commands.
// Everything streams: frames are handed on as the bytes that complete them arrive, and the text
// or JSON of each is written at once, so memory does not grow with the recording.
//
// Thread-safety: StreamDecoder, DecodedJsonStream and RecordingDecoder are for one thread at a
// time; the free functions are pure.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "fdm/common/result.h"
#include "fdm/hwlink/frame_codec.h"
#include "fdm/hwlink/recorder.h"

namespace fdm::hwlink {

// One decoded frame.
struct DecodedFrame {
  Direction direction = Direction::kHostToMachine;
  Duration offset{0};  // time of the chunk that completed it
  uint8_t type = 0;    // raw type byte
  uint16_t seq = 0;
  size_t wire_size = 0;
  std::string summary;                // one line, without the commands
  uint64_t first_index = 0;           // DATA: absolute index of the first command
  std::vector<std::string> commands;  // DATA: one line per command
  // ACK, NAK, PONG: the runs the machine holds beyond its received index (selective
  // acknowledgement), absolute [first, end) pairs, lowest first.
  std::vector<std::pair<uint64_t, uint64_t>> held;
};

// Splits the bytes of both directions into frames and describes each. Holds at most one
// unfinished frame per direction plus the bytes of one Feed().
class StreamDecoder {
 public:
  using FrameSink = std::function<void(const DecodedFrame&)>;

  // Decodes `bytes` that travelled in `direction`, recorded at `offset`; calls `sink` for each
  // frame they complete, in order. The frame is valid during the call only.
  void Feed(Direction direction, Duration offset, std::span<const uint8_t> bytes,
            const FrameSink& sink);

  // Garbage and CRC failures of one direction.
  const DecoderCounters& counters(Direction d) const { return at(d).decoder.counters(); }
  // Bytes of one direction waiting for the rest of a frame.
  size_t unfinished_bytes(Direction d) const { return at(d).decoder.buffered(); }
  // Bytes of one direction fed since its last whole frame ended (or since the start).
  uint64_t bytes_since_frame(Direction d) const { return at(d).fed - at(d).frame_end; }
  uint64_t frames() const { return frames_; }
  uint64_t commands() const { return commands_; }  // in DATA frames, retransmissions included
  // The time of the last whole frame; REQUIRES: frames() > 0.
  Duration last_frame_time() const { return last_frame_time_; }

 private:
  struct Side {
    FrameDecoder decoder;
    uint64_t fed = 0;        // bytes fed
    uint64_t frame_end = 0;  // stream position just after the last whole frame
  };
  Side& at(Direction d) { return sides_[static_cast<int>(d)]; }
  const Side& at(Direction d) const { return sides_[static_cast<int>(d)]; }

  Side sides_[2];
  uint64_t index_ref_ = 0;  // the last command index seen in either direction
  DecodedFrame frame_;      // reused for every frame
  uint64_t frames_ = 0;
  uint64_t commands_ = 0;
  Duration last_frame_time_{0};
};

// Text: one line a frame ("    0.001234 H>M DATA first=#0 ..."), its commands indented below.
void AppendFrameText(const DecodedFrame& frame, std::string& out);
// Text: one line of counters per direction, naming the bytes of an unfinished frame if any.
void AppendCountersText(const StreamDecoder& decoder, std::string& out);

// JSON written as it goes: {"frames": [...], "commands": n, "host_to_machine": {...},
// "machine_to_host": {...}, "complete": bool, "error": "..." (when not complete)}, indented
// like JsonWriter's pretty output. Appends to `out`, which the caller may drain at any time.
class DecodedJsonStream {
 public:
  explicit DecodedJsonStream(std::string& out);
  void Frame(const DecodedFrame& frame);
  // Closes the document; `end` is why decoding stopped (Ok: the input ended cleanly).
  // REQUIRES: called once, last.
  void Finish(const StreamDecoder& decoder, const Status& end);

 private:
  std::string& out_;
  bool any_ = false;
};

struct DecodeOptions {
  bool raw = false;   // the input is bare bytes the host sent (a capture), not a recording
  bool json = false;  // JSON instead of text
};

// A raw capture stops when this many bytes pass without a frame: a connected host sends a PING
// every 250 ms and a handshaking one a HELLO at least every 2 s (50 kB at 250000 baud), so such
// input is not a capture of a host's line (/dev/zero, a wrong file).
inline constexpr uint64_t kRawCaptureMaxGapBytes = uint64_t{1} << 20;

// A recording (or raw capture) decoded as it is read: Feed() the input in blocks of any size;
// the text or JSON of every frame completed is appended to `out` at once, so the caller writes
// and clears it after each block and memory stays bounded by the block's output.
class RecordingDecoder {
 public:
  RecordingDecoder(const DecodeOptions& options, std::string& out);
  RecordingDecoder(const RecordingDecoder&) = delete;
  RecordingDecoder& operator=(const RecordingDecoder&) = delete;

  // Decodes the next block of the input. False once decoding has stopped (a file that is not
  // a recording, a malformed record, a raw capture with no frame in kRawCaptureMaxGapBytes):
  // feed no more then.
  bool Feed(std::span<const uint8_t> block);
  // Ends the output (the counters, or the end of the JSON document) and returns why decoding
  // stopped: Ok when a whole recording (or capture) was decoded; otherwise a DataError saying
  // where the input is cut or malformed, or `input_error` (the input could not be read to its
  // end), with where decoding stopped and the time of the last whole frame added. Everything
  // before that point has been decoded. REQUIRES: called once, last.
  Status Finish(const Status& input_error = Status::Ok());

  const StreamDecoder& decoder() const { return decoder_; }
  uint64_t bytes_fed() const { return fed_; }

 private:
  void OnFrame(const DecodedFrame& frame);

  DecodeOptions options_;
  std::string& out_;
  RecordingParser parser_;
  StreamDecoder decoder_;
  std::optional<DecodedJsonStream> json_;  // JSON output only
  StreamDecoder::FrameSink sink_;
  uint64_t fed_ = 0;
  Status stop_;  // why Feed() stopped early
};

}  // namespace fdm::hwlink
