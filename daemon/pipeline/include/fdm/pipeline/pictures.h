// Pictures of a method's roads: one SVG per machine z step with every road drawn as its bead (a
// stroke as wide as the road) coloured by its layer's thickness, and travel moves as thin dashed
// lines. The colours are the slicer's (slicer::ThicknessColour, plan_writers.h): the calibrated
// thicknesses, thinnest first, blue, green, orange, red, purple; any other thickness grey. Every
// picture of a plan has the same frame, so they can be flipped through. The side view is the
// slicer's SideViewSvg.
//
// Thread-safety: pure.
#pragma once

#include <string>

#include "fdm/pipeline/pipeline.h"

namespace fdm::pipeline {

// REQUIRES: step < m.steps.size().
std::string RoadsSvg(const MethodResult& m, size_t step);

}  // namespace fdm::pipeline
