// Speeds and temperatures typed on fdmctl's command line (lengths are ParseLength's): a speed
// carries its length unit per second, a temperature is in degrees Celsius. Errors are
// InvalidArgument quoting the text; callers add the flag's name.
//
// Thread-safety: pure functions.
#pragma once

#include <string_view>

#include "fdm/common/result.h"

namespace fdm::cli {

// "0.8in/s", "20.32mm/s": millimetres per second.
Result<double> ParseSpeed(std::string_view text);

// "290" or "290C": degrees Celsius.
Result<double> ParseTemperature(std::string_view text);

}  // namespace fdm::cli
