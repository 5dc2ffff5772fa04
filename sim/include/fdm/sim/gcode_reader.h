// G-code into machine commands, so a file from any slicer runs through the same motion and
// deposition as a program file.
//
// Understood: G0/G1 (X Y Z E F), G4 (P ms or S s: a DWELL), G20/G21 (inches or millimetres),
// G90/G91 (absolute or relative X Y Z and, as in Marlin, E), M82/M83 (absolute or relative E),
// G92 (set positions; none given: all zero), G28 (HOME), M104/M109 (liquefier, M109 waits; S or
// R), M140/M190 (the bed's codes set the FDM 1600's chamber; M190 waits); comments after `;` and
// in parentheses, `N` line numbers and `*` checksums. Other G and M codes (fans, acceleration
// settings, progress) are counted and skipped; T tool changes too.
//
// - A move with X or Y and positive extrusion is a road: its volume E pi d^2 / 4 over its
//   length is the cross-section A, its head speed F, so its flow is A F and, with the stadium of
//   material.h, its width A / h + (1 - pi/4) h. Consecutive roads of equal width and flow join
//   into one ROAD of up to 20 points (corners at junction speed, as a look-ahead planner would).
// - The layer thickness comes from z: the first road at a new z emits a Z_STEP to that z, its
//   thickness the distance to the previous road's z (the first layer's: its z). Moves in z alone
//   (a lift while travelling) emit nothing; a road below the previous layer is refused.
// - Other moves in x and y are TRAVELs at F (before any F, at the axes' limits). Extrusion without
// an xy move (retraction, priming)
//   lays nothing. The end of the file is END.
// - Each command goes to the sink with its line (a joined ROAD with the line it started on, END
//   with the last line: 0 for an empty file).
//
// Errors are DataError "NAME:LINE: what", naming the word and value. Limits: a line of at most
// 64 KiB and 64 words, numbers within +-1e6 (mm, or in), at most `max_commands` commands.
//
// Thread-safety: pure; the sink is called on the caller's thread.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>

#include "fdm/common/result.h"
#include "fdm/hwlink/commands.h"

namespace fdm::sim {

inline constexpr uint64_t kGcodeInputLimitBytes = uint64_t{2} << 30;  // 2 GiB

struct GcodeOptions {
  double filament_diameter_mm = 1.75;
  uint64_t max_commands = 100'000'000;
};

struct GcodeSummary {
  uint64_t lines = 0;
  uint64_t commands = 0;
  uint64_t roads = 0;
  uint64_t travels = 0;
  uint64_t z_steps = 0;
  uint64_t skipped_codes = 0;  // G and M codes that do not change what is built
  double extruded_mm3 = 0.0;   // positive E of road moves, as volume
};

// Receives each command in order, with the line it came from; a failed Status stops reading and
// is returned as is.
using CommandSink = std::function<Status(const hwlink::Command& command, uint64_t line)>;

// Reads `text` (the file's contents; `name` for messages). InvalidArgument for an option out of
// range (filament diameter outside 0.1 to 10 mm), DataError for the file.
Result<GcodeSummary> ReadGcode(std::string_view text, std::string_view name,
                               const GcodeOptions& options, const CommandSink& sink);

}  // namespace fdm::sim
