#include "fdm/sim/replay.h"

#include <algorithm>
#include <cstring>

#include <fmt/format.h>

#include "fdm/common/input_file.h"

namespace fdm::sim {
namespace {

constexpr uint64_t kProgressEvery = 4096;

// Executes one command; a fault ends the replay.
bool Step(Machine& machine, const hwlink::Command& c, uint64_t line, ReplayOutcome& out) {
  const Executed e = machine.Execute(c);
  if (e.fault != hwlink::FaultCode::kNone) {
    out.fault = ReplayFault{out.commands, line, e.fault, e.fault_message, hwlink::FormatCommand(c)};
    return false;
  }
  ++out.commands;
  return true;
}

}  // namespace

Result<ReplayOutcome> ReplayProgram(const hwlink::ProgramFile& program, Machine& machine,
                                    const ProgressFn& progress) {
  ReplayOutcome out;
  out.header = program.header;
  std::span<const uint8_t> bytes = program.commands;
  size_t offset = 0;
  while (offset < bytes.size()) {
    hwlink::Command c;
    FDM_ASSIGN_OR_RETURN(const size_t used, hwlink::DecodeCommand(bytes.subspan(offset), c));
    offset += used;
    if (!Step(machine, c, 0, out)) break;
    if (progress && out.commands % kProgressEvery == 0) {
      progress({out.commands, static_cast<double>(offset) / bytes.size()});
    }
  }
  return out;
}

Result<ReplayOutcome> ReplayGcode(std::string_view text, std::string_view name,
                                  const GcodeOptions& options, Machine& machine,
                                  const ProgressFn& progress) {
  ReplayOutcome out;
  out.gcode = true;
  // G-code gives every move its speed (F): roads move at it, whatever the machine's setting.
  machine.SetRoadSpeed(0.0);
  uint64_t seen = 0;
  const double total_lines =
      static_cast<double>(std::max<size_t>(1, std::count(text.begin(), text.end(), '\n')));
  // A fault stops reading: the sink answers Cancelled, which is not the file's error.
  Result<GcodeSummary> s =
      ReadGcode(text, name, options, [&](const hwlink::Command& c, uint64_t line) -> Status {
        if (!Step(machine, c, line, out)) return Status::Cancelled("the machine faulted");
        if (progress && ++seen % kProgressEvery == 0) {
          progress({out.commands, std::min(1.0, static_cast<double>(line) / total_lines)});
        }
        return Status::Ok();
      });
  if (!s && out.fault && s.error().code() == StatusCode::kCancelled) return out;
  FDM_RETURN_IF_ERROR(s);
  out.gcode_summary = *s;
  return out;
}

Result<ReplayOutcome> ReplayFile(const std::string& path, const GcodeOptions& options,
                                 Machine& machine, const ProgressFn& progress) {
  // Peek at the magic with a small bounded read; then read as what it is.
  FDM_ASSIGN_OR_RETURN(InputFile file, InputFile::Read(path, kGcodeInputLimitBytes));
  const std::string_view bytes = file.bytes();
  if (bytes.size() >= sizeof(hwlink::kProgramMagic) &&
      std::memcmp(bytes.data(), hwlink::kProgramMagic, sizeof(hwlink::kProgramMagic)) == 0) {
    Result<hwlink::ProgramFile> program =
        hwlink::DecodeProgramFile({reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size()});
    if (!program) {
      return Status(program.error().code(), fmt::format("{}: {}", path, program.error().message()));
    }
    return ReplayProgram(*program, machine, progress);
  }
  return ReplayGcode(bytes, path, options, machine, progress);
}

}  // namespace fdm::sim
