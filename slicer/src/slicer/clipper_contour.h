// Contours as Clipper (libpolyclipping) paths: the one conversion the slicer and the road
// planner share. Internal to the slicer's libraries; Clipper types never reach a public header.
//
// Thread-safety: pure functions.
#pragma once

#include <clipper.hpp>

#include <span>
#include <vector>

#include "fdm/slicer/plane_slicer.h"

namespace fdm::slicer::internal {

// The points of `contour` on an integer grid of `units_per_mm` to the millimetre (1e6: Clipper's
// nanometres in the slicer; 1e3: the machine's micrometres in the road planner), each coordinate
// rounded to the nearest unit (halves away from zero). Points that round onto the one before
// them are kept once, and a last point equal to the first is dropped, so the path may have fewer
// than three points. REQUIRES: units_per_mm > 0.
ClipperLib::Path ToClipperPath(const Contour& contour, double units_per_mm);

// The closed contours as paths (see ToClipperPath), those left with fewer than three points
// dropped; open contours are skipped and counted in `open_skipped` when it is not null.
ClipperLib::Paths ToClipperPaths(std::span<const Contour> contours, double units_per_mm,
                                 uint32_t* open_skipped = nullptr);

// Closed paths on the grid of `units_per_mm` as contours (counter-clockwise outers, clockwise
// holes), with `shell` and `max_abs_nz`; paths of fewer than three points or no area dropped.
std::vector<Contour> FromClipperPaths(const ClipperLib::Paths& paths, double units_per_mm,
                                      uint32_t shell, double max_abs_nz);

}  // namespace fdm::slicer::internal
