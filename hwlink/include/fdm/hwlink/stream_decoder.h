// Turns recorded link bytes back into readable frames and commands (`fdmctl link decode`):
// each direction is split into frames by its own FrameDecoder, wire sequence numbers are widened
// to absolute command indices the way the sessions do, and every DATA frame lists its commands.
// Pure; thread-safe.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "fdm/common/json_writer.h"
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
};

struct DecodedStream {
  std::vector<DecodedFrame> frames;
  DecoderCounters host_to_machine;  // garbage and CRC failures per direction
  DecoderCounters machine_to_host;
  uint64_t commands = 0;  // commands in DATA frames (retransmissions included)
};

// Decodes recorded chunks (ParseRecording's output).
DecodedStream DecodeChunks(const std::vector<RecordedChunk>& chunks);

// Text: one line a frame ("  0.001234 H>M DATA first=#0 ..."), commands indented below,
// then the garbage counters.
std::string FormatDecoded(const DecodedStream& stream);

// JSON: {"frames": [...], "host_to_machine": {...}, "machine_to_host": {...}}.
void WriteDecodedJson(const DecodedStream& stream, JsonWriter& out);

}  // namespace fdm::hwlink
