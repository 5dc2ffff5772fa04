#include "fdm/calibdb/parameter_set.h"

#include <fmt/format.h>
#include <charconv>
#include <cmath>

namespace fdm::calibdb {
namespace {

// Parses a whole string as a finite number.
bool ParseNumber(std::string_view text, double& out) {
  if (text.empty()) return false;
  auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), out);
  return ec == std::errc() && end == text.data() + text.size() && std::isfinite(out);
}

std::string FormatTemperature(double c) { return fmt::format("{:g}", c); }

}  // namespace

std::string_view BuildStyleName(BuildStyle style) {
  return style == BuildStyle::kContour ? "contour" : "raster";
}

std::string_view FlowSettingName(FlowSetting flow) {
  return flow == FlowSetting::kDefault ? "default" : "adjusted";
}

Result<BuildStyle> ParseBuildStyle(std::string_view text) {
  if (text == "contour") return BuildStyle::kContour;
  if (text == "raster") return BuildStyle::kRaster;
  return Status::InvalidArgument("unknown build style '" + std::string(text) +
                                 "' (use contour or raster)");
}

Result<FlowSetting> ParseFlowSetting(std::string_view text) {
  if (text == "default") return FlowSetting::kDefault;
  if (text == "adjusted") return FlowSetting::kAdjusted;
  return Status::InvalidArgument("unknown flow setting '" + std::string(text) +
                                 "' (use default or adjusted)");
}

std::string FormatParameterSet(const ParameterSet& set) {
  return FormatTemperature(set.liquefier_c) + "/" + FormatTemperature(set.chamber_c) + "-" +
         std::string(BuildStyleName(set.style)) + "-" + std::string(FlowSettingName(set.flow));
}

Result<ParameterSet> ParseParameterSet(std::string_view text) {
  auto fail = [&](const std::string& why) {
    return Status::InvalidArgument(
        "parameter set '" + std::string(text) + "': " + why +
        " (write it as T_L/T_C-STYLE-FLOW, e.g. 290/50-raster-adjusted)");
  };
  size_t slash = text.find('/');
  size_t dash1 = text.find('-', slash == std::string_view::npos ? 0 : slash);
  size_t dash2 = dash1 == std::string_view::npos ? dash1 : text.find('-', dash1 + 1);
  if (slash == std::string_view::npos || dash1 == std::string_view::npos ||
      dash2 == std::string_view::npos) {
    return fail("expected four parts");
  }
  ParameterSet set;
  if (!ParseNumber(text.substr(0, slash), set.liquefier_c)) {
    return fail("the liquefier temperature is not a number");
  }
  if (!ParseNumber(text.substr(slash + 1, dash1 - slash - 1), set.chamber_c)) {
    return fail("the chamber temperature is not a number");
  }
  Result<BuildStyle> style = ParseBuildStyle(text.substr(dash1 + 1, dash2 - dash1 - 1));
  if (!style) return fail(style.error().message());
  Result<FlowSetting> flow = ParseFlowSetting(text.substr(dash2 + 1));
  if (!flow) return fail(flow.error().message());
  set.style = *style;
  set.flow = *flow;
  return set;
}

}  // namespace fdm::calibdb
