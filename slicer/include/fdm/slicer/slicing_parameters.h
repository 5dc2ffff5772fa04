// The parameters of local adaptive slicing, with units, and their validation. The defaults are
// the thesis' values: thick slabs L_max = 0.030 in, thinnest layer L_min = 0.005 in, cusp
// tolerance C_max = 0.00354 in (the cusp of a 0.005 in layer on a 45 degree slope), calibrated thin
// layers {0.005, 0.0075, 0.015} in, and a proximity tolerance of 1.0 in for contour matching.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "fdm/common/result.h"
#include "fdm/common/units.h"

namespace fdm::slicer {

// How layer thicknesses are chosen (docs/METHOD.md, section 1).
enum class SlicingMethod {
  kUniform,       // one thickness for the whole build
  kConventional,  // one thickness per slab for the whole build: the thinnest any sub-slab needs
  kLocal,         // each sub-slab its own thickness
  kLocalSplit,    // local, with each region's interior in the thickest layers that stack
                  // (a thin exterior band, a thick interior: docs/METHOD.md, section 9)
};

std::string_view SlicingMethodName(
    SlicingMethod method);  // "uniform", "conventional", "local", "local-split"
Result<SlicingMethod> ParseSlicingMethod(std::string_view text);

struct SlicingParameters {
  Length l_max = Length::In(0.030);    // thick slab height
  Length l_min = Length::In(0.005);    // thinnest layer
  Length c_max = Length::In(0.00354);  // the largest cusp height allowed
  // Thin-layer thicknesses the machine is calibrated for; each must divide l_max.
  std::vector<Length> thicknesses = {Length::In(0.005), Length::In(0.0075), Length::In(0.015)};
  Length proximity = Length::In(1.0);            // contour matching: farther apart is not connected
  Length virtual_tolerance = Length::In(0.0);    // xy projections this close count as overlapping
  Length uniform_thickness = Length::In(0.005);  // the layer of the uniform method
  // local-split: the width of the exterior band laid at the region's own thickness; the rest
  // of the section is the interior (at least one road width: the band holds the perimeters).
  Length split_band = Length::In(0.040);
};

// Checks that the parameters describe a possible slicing; InvalidArgument names the parameter,
// its value and the rule (for example "thickness 0.0070in does not divide L_max 0.0300in").
Status Validate(const SlicingParameters& params);

// The most thin layers (of the thinnest thickness used) a build's height may hold: a 10 in build
// with 0.0005 in layers. Each layer costs memory and an output file, so the count is bounded.
inline constexpr int64_t kMaxLayersInBuild = 20000;

// Checks that a build `height` tall holds at most kMaxLayersInBuild layers of the thinnest
// thickness of `params` (L_min or the uniform thickness); InvalidArgument gives the bound.
Status ValidateForBuildHeight(const SlicingParameters& params, Length height);

// The number of thin layers a thickness cuts a slab into: round(l_max / thickness).
int LayersPerSlab(const SlicingParameters& params, Length thickness);

}  // namespace fdm::slicer
