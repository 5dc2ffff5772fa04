// A build plan that does not come from the slicer: one section laid in bands of equal layers,
// bottom to top, for instance the thesis' calibration block (calibdb's calibration_block.h). Each
// band is a region of its own thickness; every layer is a machine z step.
//
// Thread-safety: pure.
#pragma once

#include <vector>

#include "fdm/common/result.h"
#include "fdm/common/units.h"
#include "fdm/slicer/build_plan.h"

namespace fdm::pipeline {

struct LayerBandSpec {
  Length thickness;
  int layers = 0;
};

// The plan of `section` (closed contours, outer counter-clockwise) laid in `bands` from z0.
// Heights are kept in nanometre ticks, so layer tops are exact to 1 nm. InvalidArgument for no
// bands, a band without layers or with a thickness outside (0, 10 mm], more than 100000 layers,
// or an empty section.
Result<slicer::BuildPlan> PlanFromBands(const std::vector<slicer::Contour>& section,
                                        const std::vector<LayerBandSpec>& bands,
                                        double z0_mm = 0.0);

}  // namespace fdm::pipeline
