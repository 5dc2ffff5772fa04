// UniteContours: the union of the areas a set of closed contours encloses, as contours again.
// Outer contours (counter-clockwise) add area and holes (clockwise) remove it; a point is inside
// the result when its winding number over the inputs is positive. So two overlapping shells of
// one part give one outline, and a void stays a hole unless another shell fills it.
//
// The result's contours are counter-clockwise outers and clockwise holes, on Clipper's integer
// grid of 1 nm; they keep the shell of the first input and the largest |n_z| of all inputs, but
// no facets (they are not sections of any one facet chain). Open polylines pass through as they
// are.
//
// Thread-safety: a pure function.
#pragma once

#include <vector>

#include "fdm/slicer/plane_slicer.h"

namespace fdm::slicer {

std::vector<Contour> UniteContours(const std::vector<Contour>& contours);

}  // namespace fdm::slicer
