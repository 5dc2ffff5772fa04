// A build's progress as fdmd reports it (a "progress" event, or the "progress" member of a job)
// and its text: a bar with the percentage, the z step, the commands, the time elapsed and the
// estimate of what remains with the clock time it ends at.
//
//   [##########----------]  50%  z step 61 of 121  3658 of 7315 commands  0:00:02 elapsed
//   ETA 0:29:29 (by 22:48:13)
//
// Thread-safety: value types and pure functions.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

namespace fdm::cli {

struct BuildProgress {
  uint64_t commands_executed = 0;
  uint64_t commands_total = 0;
  uint32_t z_step = 0;  // 0-based, as the API gives it; shown 1-based
  uint32_t z_steps = 0;
  double elapsed_s = 0.0;
  double remaining_s = 0.0;
  int64_t finish_by_unix_ms = 0;
};

// The progress in an event's data or a job's "progress" member; none when `value` is not an
// object with "commands_total" (a job not on a machine has "progress": null).
std::optional<BuildProgress> ProgressFromJson(const nlohmann::json& value);

// The part of the program executed, in [0, 1] (0 for a program without commands).
double Fraction(const BuildProgress& p);

// "[#####---------------]": `width` cells in all (at least 3), the bar rounded down so it is
// full only when the fraction is 1.
std::string Bar(double fraction, size_t width);

// One line for a terminal shorter than `columns`: the bar, percent, z step n of m, commands,
// elapsed, ETA and the finish-by clock time (shortened with FormatClock against `now_unix_ms`);
// in fewer words when the full line does not fit ("[####------]  42% z 51/121 3280/7315 cmd
// 0:00:02 ETA 0:23:26 (21:41:33)"), and cut when that does not fit either.
std::string ProgressLine(const BuildProgress& p, int64_t now_unix_ms, size_t columns = 200);

// The same without the bar, in words, for a log: "50% (z step 61 of 121, 3658 of 7315
// commands), 0:00:02 elapsed, 0:29:29 to go, done by 22:48:13".
std::string ProgressWords(const BuildProgress& p, int64_t now_unix_ms);

// `line` cut shorter than `columns` bytes (the output is ASCII), so a redrawn line never wraps.
std::string FitToWidth(std::string line, size_t columns);

}  // namespace fdm::cli
