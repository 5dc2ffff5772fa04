#include "fdm/common/units.h"

#include <fmt/format.h>

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>

namespace fdm {

std::string_view LengthUnitSymbol(LengthUnit unit) {
  switch (unit) {
    case LengthUnit::kInch:
      return "in";
    case LengthUnit::kCentimetre:
      return "cm";
    case LengthUnit::kMetre:
      return "m";
    case LengthUnit::kMillimetre:
      break;
  }
  return "mm";
}

Result<LengthUnit> ParseLengthUnit(std::string_view text) {
  if (text == "mm" || text == "millimetre" || text == "millimetres" || text == "millimeter" ||
      text == "millimeters") {
    return LengthUnit::kMillimetre;
  }
  if (text == "in" || text == "inch" || text == "inches") return LengthUnit::kInch;
  if (text == "cm" || text == "centimetre" || text == "centimetres" || text == "centimeter" ||
      text == "centimeters") {
    return LengthUnit::kCentimetre;
  }
  if (text == "m" || text == "metre" || text == "metres" || text == "meter" || text == "meters") {
    return LengthUnit::kMetre;
  }
  return Status::InvalidArgument("unknown length unit '" + std::string(text) +
                                 "' (use mm, cm, m or in)");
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
  return fmt::format("{:.{}f}{}", length.In(unit), decimals, LengthUnitSymbol(unit));
}

}  // namespace fdm
