// Offline replay: a program file (hwlink/program_file.h) or a G-code file (gcode_reader.h) run
// through a Machine without a link, command after command, as fast as the host allows. A fault
// stops the replay where it happened (the machine keeps what it built until then).
//
// Thread-safety: runs on the caller's thread; the progress callback is called there.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>

#include "fdm/common/result.h"
#include "fdm/hwlink/program_file.h"
#include "fdm/sim/gcode_reader.h"
#include "fdm/sim/machine.h"

namespace fdm::sim {

struct ReplayProgress {
  uint64_t commands = 0;  // executed so far
  double fraction = 0.0;  // of the input, 0 to 1
};
// Called every few thousand commands.
using ProgressFn = std::function<void(const ReplayProgress&)>;

struct ReplayFault {
  uint64_t command_index = 0;  // among the commands replayed, from 0
  uint64_t line = 0;           // the G-code line, 0 for a program file
  hwlink::FaultCode code = hwlink::FaultCode::kNone;
  std::string message;
  std::string command;  // FormatCommand of the command
};

struct ReplayOutcome {
  bool gcode = false;
  uint64_t commands = 0;  // executed without a fault
  std::optional<ReplayFault> fault;
  GcodeSummary gcode_summary;    // for G-code input
  hwlink::ProgramHeader header;  // for a program file
};

Result<ReplayOutcome> ReplayProgram(const hwlink::ProgramFile& program, Machine& machine,
                                    const ProgressFn& progress = {});
// `name` is for messages. The errors of ReadGcode.
Result<ReplayOutcome> ReplayGcode(std::string_view text, std::string_view name,
                                  const GcodeOptions& options, Machine& machine,
                                  const ProgressFn& progress = {});
// A program file (told by its magic) or else G-code. NotFound for a missing or unreadable file,
// OutOfRange over the size limit (2 GiB, kGcodeInputLimitBytes), DataError for a
// damaged program or malformed G-code.
Result<ReplayOutcome> ReplayFile(const std::string& path, const GcodeOptions& options,
                                 Machine& machine, const ProgressFn& progress = {});

}  // namespace fdm::sim
