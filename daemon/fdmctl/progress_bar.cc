#include "progress_bar.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "daemon_client.h"
#include "start_time.h"

namespace fdm::cli {
namespace {

uint64_t Count(const nlohmann::json& value, std::string_view key) {
  return static_cast<uint64_t>(std::max<int64_t>(0, IntOf(value, key)));
}

std::string Steps(const BuildProgress& p) {
  // While the machine homes and heats, before its first z step, the step is 0 of the program.
  return fmt::format("z step {} of {}", std::min(p.z_step + 1, p.z_steps), p.z_steps);
}

}  // namespace

std::optional<BuildProgress> ProgressFromJson(const nlohmann::json& value) {
  if (!value.is_object() || MemberOf(value, "commands_total") == nullptr) return std::nullopt;
  BuildProgress p;
  p.commands_executed = Count(value, "commands_executed");
  p.commands_total = Count(value, "commands_total");
  p.z_step = static_cast<uint32_t>(std::min<uint64_t>(Count(value, "z_step"), UINT32_MAX));
  p.z_steps = static_cast<uint32_t>(std::min<uint64_t>(Count(value, "z_steps"), UINT32_MAX));
  p.elapsed_s = NumberOf(value, "elapsed_s");
  p.remaining_s = NumberOf(value, "remaining_s");
  p.finish_by_unix_ms = IntOf(value, "finish_by_unix_ms");
  return p;
}

double Fraction(const BuildProgress& p) {
  if (p.commands_total == 0) return 0.0;
  return std::clamp(
      static_cast<double>(p.commands_executed) / static_cast<double>(p.commands_total), 0.0, 1.0);
}

std::string Bar(double fraction, size_t width) {
  width = std::max<size_t>(width, 3);
  const size_t cells = width - 2;
  const double f = std::isfinite(fraction) ? std::clamp(fraction, 0.0, 1.0) : 0.0;
  const size_t full = static_cast<size_t>(std::floor(f * static_cast<double>(cells)));
  return "[" + std::string(full, '#') + std::string(cells - full, '-') + "]";
}

std::string ProgressLine(const BuildProgress& p, int64_t now_unix_ms, size_t columns) {
  const double f = Fraction(p);
  const double percent = std::floor(f * 100);
  const std::string clock = FormatClock(p.finish_by_unix_ms, now_unix_ms);
  std::string line =
      fmt::format("{} {:3.0f}%  {}  {} of {} commands  {} elapsed  ETA {} (by {})", Bar(f, 22),
                  percent, Steps(p), p.commands_executed, p.commands_total,
                  FormatDurationS(p.elapsed_s), FormatDurationS(p.remaining_s), clock);
  if (line.size() < columns) return line;
  // An 80-column terminal: the same figures, shorter.
  line = fmt::format("{} {:3.0f}% z {}/{} {}/{} cmd {} ETA {} ({})", Bar(f, 12), percent,
                     std::min(p.z_step + 1, p.z_steps), p.z_steps, p.commands_executed,
                     p.commands_total, FormatDurationS(p.elapsed_s), FormatDurationS(p.remaining_s),
                     clock);
  return FitToWidth(std::move(line), columns);
}

std::string ProgressWords(const BuildProgress& p, int64_t now_unix_ms) {
  return fmt::format("{:.0f}% ({}, {} of {} commands), {} elapsed, {} to go, done by {}",
                     std::floor(Fraction(p) * 100), Steps(p), p.commands_executed, p.commands_total,
                     FormatDurationS(p.elapsed_s), FormatDurationS(p.remaining_s),
                     FormatClock(p.finish_by_unix_ms, now_unix_ms));
}

std::string FitToWidth(std::string line, size_t columns) {
  if (columns > 1 && line.size() >= columns) line.resize(columns - 1);
  return line;
}

}  // namespace fdm::cli
