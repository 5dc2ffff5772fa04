#include "quantities.h"

#include <charconv>
#include <cmath>
#include <string>

#include "fdm/common/units.h"

namespace fdm::cli {

Result<double> ParseSpeed(std::string_view text) {
  if (text.size() < 3 || text.substr(text.size() - 2) != "/s") {
    return Status::InvalidArgument("speed '" + std::string(text) +
                                   "' needs a unit per second, e.g. 0.8in/s or 20.32mm/s");
  }
  Result<Length> l = ParseLength(text.substr(0, text.size() - 2));
  if (!l) return l.error().WithContext("speed");
  return l->mm();
}

Result<double> ParseTemperature(std::string_view text) {
  std::string_view s = text;
  if (!s.empty() && (s.back() == 'C' || s.back() == 'c')) s.remove_suffix(1);
  double value = 0.0;
  auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  if (s.empty() || ec != std::errc() || end != s.data() + s.size() || !std::isfinite(value)) {
    return Status::InvalidArgument("'" + std::string(text) +
                                   "' is not a temperature in degrees Celsius (e.g. 290 or 290C)");
  }
  return value;
}

}  // namespace fdm::cli
