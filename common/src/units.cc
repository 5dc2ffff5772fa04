#include "fdm/common/units.h"

#include <fmt/format.h>

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>

namespace fdm {

std::string_view LengthUnitSymbol(LengthUnit unit) {
  return unit == LengthUnit::kInch ? "in" : "mm";
}

Result<LengthUnit> ParseLengthUnit(std::string_view text) {
  if (text == "mm" || text == "millimetre" || text == "millimetres" || text == "millimeter" ||
      text == "millimeters") {
    return LengthUnit::kMillimetre;
  }
  if (text == "in" || text == "inch" || text == "inches") return LengthUnit::kInch;
  return Status::InvalidArgument("unknown length unit '" + std::string(text) + "' (use mm or in)");
}

Result<Length> ParseLength(std::string_view text) {
  std::string_view s = text;
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  double value = 0.0;
  auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  if (ec != std::errc() || !std::isfinite(value)) {
    return Status::InvalidArgument("'" + std::string(text) +
                                   "' is not a length (e.g. 0.030in or 0.76mm)");
  }
  std::string_view unit_text(end, static_cast<size_t>(s.data() + s.size() - end));
  while (!unit_text.empty() && unit_text.front() == ' ') unit_text.remove_prefix(1);
  if (unit_text.empty()) {
    return Status::InvalidArgument("length '" + std::string(text) + "' has no unit: write it as " +
                                   std::string(s) + "mm or " + std::string(s) + "in");
  }
  Result<LengthUnit> unit = ParseLengthUnit(unit_text);
  if (!unit) return unit.error().WithContext("length '" + std::string(text) + "'");
  return Length::Mm(value * MillimetresPer(*unit));
}

std::string FormatLength(Length length, LengthUnit unit, int decimals) {
  return fmt::format("{:.{}f}{}", length.In(unit), decimals,
                     unit == LengthUnit::kInch ? "in" : "mm");
}

}  // namespace fdm
