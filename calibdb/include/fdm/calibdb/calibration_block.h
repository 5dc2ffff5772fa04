// The thesis' calibration block (chapter 4) as a build plan: a 1.0 x 1.0 x 0.72 in solid built
// bottom to top as 36 x 0.0050, 24 x 0.0075, 18 x 0.0100 and 12 x 0.0150 in layers (0.18 in per
// band), for one parameter set. Each band carries the road width its roads are commanded at.
//
// The road planner will consume this plan: it lays each listed layer over the block's square
// section at the band's thickness and width, asking the profile's FlowModel for the flow rate.
// Until the slicer's own build plan type exists, this value type is the hand-over.
//
// Thread-safety: value types; MakeCalibrationBlockPlan is pure.
#pragma once

#include <vector>

#include "fdm/calibdb/parameter_set.h"
#include "fdm/common/units.h"

namespace fdm::calibdb {

// A run of equal layers, bottom to top.
struct LayerBand {
  Length thickness;
  int layers = 0;
  Length road_width;  // the width the band's roads are commanded at (see RoadWidthFor)
};

// One layer of the plan: where its top is and how thick it is.
struct PlannedLayer {
  Length z_top;
  Length thickness;
  int band = 0;  // index into CalibrationBlockPlan::bands
};

struct CalibrationBlockPlan {
  Length size_x;
  Length size_y;
  Length size_z;
  ParameterSet parameters;
  std::vector<LayerBand> bands;      // bottom to top
  std::vector<PlannedLayer> layers;  // every layer, bottom to top; sum of band counts
};

// The four layer thicknesses of the block, thinnest (bottom) first: 0.0050, 0.0075, 0.0100 and
// 0.0150 in.
std::vector<Length> CalibrationBlockThicknesses();

// A thickness within this of a block layer is that layer: 5 micrometres, half the 0.01 mm step of
// a metric gauge reading, so a thickness written to two decimals of a millimetre (0.13mm, 0.19mm,
// 0.25mm, 0.38mm) or to five decimals of an inch finds its layer. The layers are at least
// 63.5 micrometres apart, so no value is near two.
inline constexpr double kBlockLayerToleranceMm = 0.005;

// The block layer `typed` stands for, as the block defines it (0.19mm gives 0.0075in exactly).
// InvalidArgument when no layer is within kBlockLayerToleranceMm, naming the nearest one
// ("did you mean 0.1270mm (0.0050in)?").
Result<Length> BlockLayerFor(Length typed);

// The road widths each band is measured at, narrow to wide: 0.016, 0.022 and 0.030 in. A fit
// needs at least two flows per thickness; the third checks the curve's shape between them.
std::vector<Length> CalibrationRoadWidths();

// The commanded road width for a band. Default flow: the vendor's 0.014 in for the 0.0050 and
// 0.0075 in layers and the standard 0.020 in for the thicker ones. Adjusted flow: 0.020 in for
// every band (the thesis found wider roads better on the thin layers; its exact figures were not
// recovered, so the standard width is used).
Length RoadWidthFor(Length thickness, FlowSetting flow);

// The block for `parameters`. Layer z tops are computed from integer layer counts, so the top of
// the last layer is 0.72 in to rounding.
CalibrationBlockPlan MakeCalibrationBlockPlan(const ParameterSet& parameters);

}  // namespace fdm::calibdb
