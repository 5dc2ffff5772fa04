// Writing a BuildPlan out: the Stratasys slice format (SSL, "Slice V0", inches), the Common Layer
// Interface (CLI 2.0, ASCII or binary, millimetres), an SVG picture per machine z step, and a
// side view of the build (an xz section) with each region's layers, coloured by thickness.
//
// SSL holds one thickness per layer record, so the plan is written as one "Z z dz" record per
// (z, thickness) pair, ordered by z (then thickness). CLI stores z only; each (part, thickness)
// gets a label ($$LABEL), so a layer's thickness is the difference to that label's previous
// layer wherever the part keeps its thickness from slab to slab.
#pragma once

#include <string>

#include "fdm/common/status.h"
#include "fdm/slicer/build_plan.h"

namespace fdm::slicer {

// The colour pictures give a layer of `thickness_mm` (an SVG colour, "#2f6fd0"): the calibrated
// thicknesses of `params`, thinnest first, are blue, green, orange, red, purple; any other
// thickness is grey.
std::string ThicknessColour(double thickness_mm, const SlicingParameters& params);

std::string SslText(const BuildPlan& plan, const std::string& name);

enum class CliEncoding { kAscii, kBinary };
std::string CliBytes(const BuildPlan& plan, CliEncoding encoding);

// The contours deposited at machine step `step`, in the xy plane, coloured by thickness.
std::string LayerSvg(const BuildPlan& plan, size_t step);

// The build cut by the plane y = `y_mm`, seen from -y: each layer of each region as a band from
// its bottom to its top, coloured by its thickness, with its top drawn as a line.
std::string SideViewSvg(const BuildPlan& plan, double y_mm);

// Writes SSL, both CLI encodings, the side view and (when `layer_svgs`) one SVG per step into
// `dir` (created if missing), named <stem>.ssl, <stem>.cli, <stem>.bin.cli, <stem>.side.svg,
// <stem>.layers/NNNNN.svg. IoError names the file that could not be written.
Status WritePlanFiles(const BuildPlan& plan, const std::string& dir, const std::string& stem,
                      double side_view_y_mm, bool layer_svgs);

}  // namespace fdm::slicer
