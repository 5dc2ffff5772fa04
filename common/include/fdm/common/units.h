// Lengths with explicit units. Everything inside fdmd is in millimetres; inches appear only at the
// edges (the thesis' parameters, SSL files, flags such as --units in). A length typed by a user
// always carries its unit ("0.030in", "0.76mm"); a bare number is refused.
#pragma once

#include <string>
#include <string_view>

#include "fdm/common/result.h"

namespace fdm {

// A unit of length that a file or a flag may be expressed in. Scanned meshes often come in metres,
// some CAD exports in centimetres.
enum class LengthUnit { kMillimetre, kInch, kCentimetre, kMetre };

inline constexpr double kMillimetresPerInch = 25.4;

// Millimetres in one `unit`.
constexpr double MillimetresPer(LengthUnit unit) {
  switch (unit) {
    case LengthUnit::kInch:
      return kMillimetresPerInch;
    case LengthUnit::kCentimetre:
      return 10.0;
    case LengthUnit::kMetre:
      return 1000.0;
    case LengthUnit::kMillimetre:
      break;
  }
  return 1.0;
}

// "mm", "in", "cm" or "m".
std::string_view LengthUnitSymbol(LengthUnit unit);

// Parses "mm", "in", "cm" or "m" (also "millimetre(s)", "inch(es)", "centimetre(s)",
// "metre(s)" and the -er spellings); anything else is an invalid argument.
Result<LengthUnit> ParseLengthUnit(std::string_view text);

// A length, stored in millimetres. Construct with Mm() or In() so the unit is always visible.
class Length {
 public:
  constexpr Length() = default;
  static constexpr Length Mm(double mm) { return Length(mm); }
  static constexpr Length In(double inches) { return Length(inches * kMillimetresPerInch); }

  constexpr double mm() const { return mm_; }
  constexpr double in() const { return mm_ / kMillimetresPerInch; }
  constexpr double In(LengthUnit unit) const { return mm_ / MillimetresPer(unit); }

  friend constexpr bool operator==(Length, Length) = default;
  friend constexpr auto operator<=>(Length, Length) = default;
  friend constexpr Length operator+(Length a, Length b) { return Length(a.mm_ + b.mm_); }
  friend constexpr Length operator-(Length a, Length b) { return Length(a.mm_ - b.mm_); }
  friend constexpr Length operator*(Length a, double s) { return Length(a.mm_ * s); }
  friend constexpr Length operator*(double s, Length a) { return Length(a.mm_ * s); }
  friend constexpr Length operator/(Length a, double s) { return Length(a.mm_ / s); }
  friend constexpr double operator/(Length a, Length b) { return a.mm_ / b.mm_; }

 private:
  explicit constexpr Length(double mm) : mm_(mm) {}
  double mm_ = 0.0;
};

// Parses a number followed by its unit, "0.030in", "0.76 mm", "1e-3in". A number without a unit,
// an unknown unit, or a non-finite number is an invalid argument whose message quotes the text.
Result<Length> ParseLength(std::string_view text);

// Formats a length in `unit` with the unit symbol, e.g. "0.0300in".
std::string FormatLength(Length length, LengthUnit unit, int decimals = 4);

}  // namespace fdm
