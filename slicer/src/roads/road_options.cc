#include "fdm/roads/road_options.h"

#include <cmath>
#include <string>

namespace fdm::roads {

std::string_view FillStyleName(FillStyle style) {
  return style == FillStyle::kContour ? "contour" : "raster";
}

Result<FillStyle> ParseFillStyle(std::string_view text) {
  if (text == "contour") return FillStyle::kContour;
  if (text == "raster") return FillStyle::kRaster;
  return Status::InvalidArgument("fill style '" + std::string(text) + "': give contour or raster");
}

Status Validate(const RoadOptions& o) {
  auto width_ok = [](Length w) { return std::isfinite(w.mm()) && w.mm() > 0.0 && w.mm() < 60.0; };
  if (!width_ok(o.road_width)) {
    return Status::InvalidArgument("road width " + FormatLength(o.road_width, LengthUnit::kInch) +
                                   " must be positive and below 60mm");
  }
  for (const auto& [h, w] : o.width_by_thickness) {
    if (!width_ok(w)) {
      return Status::InvalidArgument("road width " + FormatLength(w, LengthUnit::kInch) +
                                     " for layers of " + FormatLength(h, LengthUnit::kInch) +
                                     " must be positive and below 60mm");
    }
  }
  if (o.perimeters < 1 || o.perimeters > 20) {
    return Status::InvalidArgument("perimeters " + std::to_string(o.perimeters) + ": give 1 to 20");
  }
  if (!(o.sliver_report_mm2 >= 0.0) || !std::isfinite(o.sliver_report_mm2)) {
    return Status::InvalidArgument("the sliver report threshold must be a finite area >= 0 mm2");
  }
  if (!(o.arc_tolerance.mm() > 0.0) || o.arc_tolerance.mm() > 0.01) {
    return Status::InvalidArgument("arc tolerance " +
                                   FormatLength(o.arc_tolerance, LengthUnit::kMillimetre) +
                                   ": give more than 0mm and at most 0.01mm");
  }
  return Status::Ok();
}

Length RoadWidthFor(const RoadOptions& options, Length thickness) {
  for (const auto& [h, w] : options.width_by_thickness) {
    if (std::abs(h.mm() - thickness.mm()) <= 0.0005) return w;
  }
  return options.road_width;
}

}  // namespace fdm::roads
