// fdmctl link: tools for the machine link. `decode FILE` turns a recorded session (the exact
// bytes both ways, as the link recorder writes them) back into frames and commands.
#include <cstdio>
#include <string>
#include <vector>

#include "args.h"
#include "commands.h"
#include "fdm/common/input_file.h"
#include "fdm/common/json_writer.h"
#include "fdm/hwlink/recorder.h"
#include "fdm/hwlink/stream_decoder.h"

namespace fdm::cli {
namespace {

const std::vector<FlagSpec> kFlags = {
    {"json", false, "print one JSON document instead of text", ""},
    {"raw", false, "FILE is bare bytes sent by the host (a capture), not a recording", ""},
};

constexpr const char* kHelp =
    "Usage: fdmctl link decode FILE [--json] [--raw]\n"
    "\n"
    "Decodes a recorded link session: every frame each way with its time, type and fields,\n"
    "the commands of every DATA frame with their absolute indices, and the bytes each side\n"
    "threw away (CRC failures, resynchronisation). docs/PROTOCOL.md describes the frames.\n"
    "Exit code 0 when decoded, 65 when FILE is not a recording, 66 when it cannot be read.\n"
    "\n";

int Decode(const std::string& path, bool json, bool raw) {
  Result<InputFile> file = InputFile::Read(path, kStreamInputLimitBytes);
  if (!file) {
    std::fprintf(stderr, "fdmctl link decode: %s\n", file.error().message().c_str());
    return kExitNoInput;
  }
  std::vector<hwlink::RecordedChunk> chunks;
  if (raw) {
    hwlink::RecordedChunk c;
    c.bytes.assign(file->bytes().begin(), file->bytes().end());
    chunks.push_back(std::move(c));
  } else {
    Result<std::vector<hwlink::RecordedChunk>> parsed = hwlink::ParseRecording(file->bytes());
    if (!parsed) {
      std::fprintf(stderr, "fdmctl link decode: %s: %s\n", path.c_str(),
                   parsed.error().message().c_str());
      return kExitDataErr;
    }
    chunks = std::move(*parsed);
  }
  hwlink::DecodedStream stream = hwlink::DecodeChunks(chunks);
  if (json) {
    JsonWriter out;
    hwlink::WriteDecodedJson(stream, out);
    std::printf("%s\n", out.str().c_str());
  } else {
    std::fputs(hwlink::FormatDecoded(stream).c_str(), stdout);
  }
  return kExitOk;
}

}  // namespace

int RunLink(const std::vector<std::string>& argv) {
  Result<Args> args = Args::Parse(argv, kFlags);
  if (!args) {
    std::fprintf(stderr, "fdmctl link: %s\n", args.error().message().c_str());
    return kExitUsage;
  }
  if (args->help()) {
    std::printf("%s%s", kHelp, FormatFlags(kFlags).c_str());
    return kExitOk;
  }
  const std::vector<std::string>& pos = args->positional();
  if (pos.empty() || pos.front() != "decode") {
    std::fprintf(
        stderr, "fdmctl link: %s (see fdmctl link --help)\n",
        pos.empty() ? "no subcommand given" : ("unknown subcommand '" + pos.front() + "'").c_str());
    return kExitUsage;
  }
  if (pos.size() != 2) {
    std::fprintf(stderr, "fdmctl link decode: give exactly one FILE\n");
    return kExitUsage;
  }
  return Decode(pos[1], args->Has("json"), args->Has("raw"));
}

}  // namespace fdm::cli
