// How a layer is turned into roads: the standard road width (from the profile), how many
// perimeters, and the fill style. The flow of every road comes from the FlowModel, not from here.
//
// Thread-safety: value types and pure functions.
#pragma once

#include <string_view>
#include <utility>
#include <vector>

#include "fdm/common/result.h"
#include "fdm/common/units.h"

namespace fdm::roads {

enum class FillStyle {
  kContour,  // offsets of the contour, one road width apart, to the centre
  kRaster,   // parallel roads; along x on even layer numbers, along y on odd ones
};

std::string_view FillStyleName(FillStyle style);  // "contour", "raster"
Result<FillStyle> ParseFillStyle(std::string_view text);

struct RoadOptions {
  Length road_width = Length::In(0.020);  // the standard width, every thickness
  // Widths for particular thicknesses (within 0.5 um), overriding road_width there.
  std::vector<std::pair<Length, Length>> width_by_thickness;
  int perimeters = 1;  // one or more
  FillStyle fill = FillStyle::kRaster;
  bool gap_fill = true;  // lay narrower calibrated widths in gaps the standard width misses
  // Slivers (pieces narrower than the narrowest calibrated road) this large or larger are
  // listed one by one; all of them count in LayerRoads::sliver_area_mm2.
  double sliver_report_mm2 = 0.02;
  // Round joins are approximated by chords this close to the true arc.
  Length arc_tolerance = Length::Mm(0.0005);
};

// InvalidArgument naming the option: a non-positive width, perimeters outside 1..20, a negative
// threshold, an arc tolerance outside (0, 0.01 mm].
Status Validate(const RoadOptions& options);

// The road width for layers of `thickness`.
Length RoadWidthFor(const RoadOptions& options, Length thickness);

}  // namespace fdm::roads
