// fdmctl link: tools for the machine link. `decode FILE` turns a recorded session (the exact
// bytes both ways, as the link recorder writes them) back into frames and commands, streaming:
// memory stays constant whatever the size of FILE.
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <optional>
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
    "The file is decoded as it is read, in constant memory, whatever its size. A recording cut\n"
    "short (its recorder was killed) is decoded up to the cut, which is then reported.\n"
    "With --raw, input in which 1 MiB passes without a frame is not a host's line and stops.\n"
    "Exit code 0 when decoded, 65 when FILE is not a recording or is cut short or malformed\n"
    "(everything before the fault is printed), 66 when it cannot be read, 74 when the output\n"
    "cannot be written.\n"
    "\n";

// Bytes read at a time; the output of one block is written before the next is read.
constexpr size_t kBlockBytes = 64 * 1024;

// Writes and clears `out`; false when stdout fails.
bool Drain(std::string& out) {
  const bool ok = std::fwrite(out.data(), 1, out.size(), stdout) == out.size();
  out.clear();
  return ok;
}

int Decode(const std::string& path, bool json, bool raw) {
  Result<InputStream> in = InputStream::Open(path, kStreamInputLimitBytes);
  if (!in) {
    std::fprintf(stderr, "fdmctl link decode: %s\n", in.error().message().c_str());
    return in.error().code() == StatusCode::kNotFound ? kExitNoInput : kExitDataErr;
  }
  std::string out;
  hwlink::RecordingDecoder decoder({.raw = raw, .json = json}, out);
  std::vector<char> block(kBlockBytes);
  Status input;
  bool written = true;
  for (;;) {
    Result<size_t> n = in->Read(block);
    if (!n) {
      input = n.status();
      break;
    }
    if (*n == 0) break;
    const bool more =
        decoder.Feed({reinterpret_cast<const uint8_t*>(block.data()), static_cast<size_t>(*n)});
    written = Drain(out) && written;
    if (!more || !written) break;
  }
  const Status end = decoder.Finish(input);
  written = Drain(out) && std::fflush(stdout) == 0 && written;
  if (!written) {
    std::fprintf(stderr, "fdmctl link decode: cannot write the output: %s\n", std::strerror(errno));
    return kExitIoErr;
  }
  if (!end.ok()) {
    // Messages of the input stream start with the path already.
    const bool named = end.message().rfind(path + ":", 0) == 0;
    std::fprintf(stderr, "fdmctl link decode: %s%s%s\n", named ? "" : path.c_str(),
                 named ? "" : ": ", end.message().c_str());
    return end.code() == StatusCode::kNotFound ? kExitNoInput : kExitDataErr;
  }
  return kExitOk;
}

}  // namespace

int RunLink(const std::vector<std::string>& argv) {
  Args args;
  if (std::optional<int> exit = ParseOrExit("fdmctl link", argv, kFlags, kHelp, args)) {
    return *exit;
  }
  const std::vector<std::string>& pos = args.positional();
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
  return Decode(pos[1], args.Has("json"), args.Has("raw"));
}

}  // namespace fdm::cli
