// The build parameters a calibration run is made with (thesis, chapter 4): liquefier and chamber
// temperature, build style, and whether the flow rates are the defaults or adjusted ones.
// Value types and their text forms; they parse what they format.
//
// Thread-safety: value types; the functions are pure.
#pragma once

#include <string>
#include <string_view>

#include "fdm/common/result.h"

namespace fdm::calibdb {

// How the roads of a layer are laid: perimeter first then inward (contour), or back and forth.
enum class BuildStyle { kContour, kRaster };

// Whether a run uses the profile's default road widths or the adjusted (wider) thin-layer ones.
enum class FlowSetting { kDefault, kAdjusted };

// "contour" / "raster", "default" / "adjusted".
std::string_view BuildStyleName(BuildStyle style);
std::string_view FlowSettingName(FlowSetting flow);
// InvalidArgument naming the allowed values.
Result<BuildStyle> ParseBuildStyle(std::string_view text);
Result<FlowSetting> ParseFlowSetting(std::string_view text);

struct ParameterSet {
  double liquefier_c = 270.0;
  double chamber_c = 70.0;
  BuildStyle style = BuildStyle::kRaster;
  FlowSetting flow = FlowSetting::kDefault;

  friend bool operator==(const ParameterSet&, const ParameterSet&) = default;
};

// "290/50-raster-adjusted": T_L/T_C in degrees Celsius, build style, flow setting.
std::string FormatParameterSet(const ParameterSet& set);
// Parses the form FormatParameterSet writes. InvalidArgument quoting the text on any mistake.
Result<ParameterSet> ParseParameterSet(std::string_view text);

}  // namespace fdm::calibdb
