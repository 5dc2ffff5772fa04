// Fuzz target: the recording parser and the stream decoder behind `fdmctl link decode`. Input:
// a flags byte (bit 0: put "FDMLREC1" in front, so that the records are reached; bit 1: decode
// as a raw capture; bit 2: JSON), a block size byte (the input is fed 1 to 256 bytes at a time),
// a cut byte (where a prefix of the input is cut, as a crash cuts a recording), then the input.
// Checked: the output and the verdict do not depend on how the input is split into blocks; the
// output of one block is bounded; a prefix of the input decodes to a prefix of the frames; the
// JSON output is one valid document whose frame count and verdict are the decoder's.
#include <nlohmann/json.hpp>

#include <cstdint>
#include <span>
#include <string>

#include "fdm/hwlink/recorder.h"
#include "fdm/hwlink/stream_decoder.h"
#include "fuzz_check.h"

namespace {

using namespace fdm::hwlink;

// Output bytes one input byte may produce at most: a DATA frame of one-byte END commands gives
// about 40 bytes of text or JSON per byte, a FAULT message of control characters 6 (\u00xx).
constexpr size_t kMaxOutputPerByte = 64;
constexpr size_t kMaxOutputPerFeed = 1024;  // a frame's fixed text, the JSON opening

struct Decoded {
  std::string out;
  fdm::Status end;
  uint64_t frames = 0;
};

Decoded Decode(std::span<const uint8_t> input, const DecodeOptions& options, size_t block) {
  Decoded d;
  RecordingDecoder decoder(options, d.out);
  for (size_t pos = 0; pos < input.size(); pos += block) {
    const std::span<const uint8_t> b = input.subspan(pos, std::min(block, input.size() - pos));
    const size_t before = d.out.size();
    const bool more = decoder.Feed(b);
    // The frames a block completes hold its bytes and at most one unfinished frame per direction.
    FUZZ_CHECK(d.out.size() - before <=
               kMaxOutputPerByte * (b.size() + 2 * kMaxWireFrameSize) + kMaxOutputPerFeed);
    if (!more) break;
  }
  d.end = decoder.Finish();
  d.frames = decoder.decoder().frames();
  return d;
}

// The text output without its two closing counter lines.
std::string FramesText(const std::string& text) {
  size_t end = text.size();
  for (int k = 0; k < 3 && end > 0 && end != std::string::npos; ++k)
    end = text.rfind('\n', end - 1);
  return end == std::string::npos ? std::string() : text.substr(0, end + 1);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 3) return 0;
  const uint8_t flags = data[0];
  const size_t block = size_t{data[1]} + 1;
  std::string file = (flags & 1) ? std::string(kRecordingMagic) : std::string();
  file.append(reinterpret_cast<const char*>(data + 3), size - 3);
  const std::span<const uint8_t> input(reinterpret_cast<const uint8_t*>(file.data()), file.size());
  const DecodeOptions text{.raw = (flags & 2) != 0, .json = false};

  const Decoded whole = Decode(input, text, input.size() + 1);
  const Decoded split = Decode(input, text, block);
  FUZZ_CHECK(split.out == whole.out);
  FUZZ_CHECK(split.end.code() == whole.end.code() && split.end.message() == whole.end.message());

  const size_t cut = input.size() * data[2] / 255;
  const Decoded prefix = Decode(input.first(cut), text, block);
  const std::string frames = FramesText(whole.out), cut_frames = FramesText(prefix.out);
  FUZZ_CHECK(frames.compare(0, cut_frames.size(), cut_frames) == 0);
  FUZZ_CHECK(prefix.frames <= whole.frames);

  if (flags & 4) {
    const Decoded json = Decode(input, {.raw = text.raw, .json = true}, block);
    const nlohmann::json doc = nlohmann::json::parse(json.out, nullptr, /*allow_exceptions=*/false);
    FUZZ_CHECK(!doc.is_discarded());
    FUZZ_CHECK(doc["frames"].size() == whole.frames);
    FUZZ_CHECK(doc["complete"] == whole.end.ok());
    FUZZ_CHECK(whole.end.ok() || doc["error"] == whole.end.message());
  }
  return 0;
}
