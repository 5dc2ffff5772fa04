// Clipper (libpolyclipping) helpers shared by the roads library: contours and roads to integer
// paths on the machine grid (1 unit = 1 um), offsets with round joins, boolean operations and
// areas. Internal to fdm_roads; Clipper types never reach a public header.
#pragma once

#include <polyclipping/clipper.hpp>

#include <span>
#include <vector>

#include "fdm/roads/road.h"
#include "fdm/slicer/plane_slicer.h"

namespace fdm::roads::internal {

namespace cl = ClipperLib;

// The closed contours snapped to the grid and joined by the non-zero rule (outer contours
// counter-clockwise, holes clockwise), without the points that lie within 1 um of the line
// through their neighbours. Open contours are skipped and counted in `open_skipped`.
cl::Paths ContoursToPaths(std::span<const slicer::Contour> contours, uint32_t* open_skipped);

// The islands of a polygon set: each outer ring with its holes (a ring inside a hole is an island
// of its own).
std::vector<cl::Paths> Islands(const cl::Paths& polygons);

// `polygons` offset by `delta_um` (negative: inward), round joins within `arc_tolerance_um`.
cl::Paths Offset(const cl::Paths& polygons, double delta_um, double arc_tolerance_um);

// How the ends of an open road are swept: round for the bead as laid, square (butt, not beyond
// the end points) for its band, whose area is the road's volume over the thickness.
enum class Ends { kRound, kButt };

// Offset() of a fill loop by one more pitch, with vertices that rounding made redundant (within
// 1.5 um of the line through their neighbours) removed, so that loop after loop does not gather
// zigzags of the grid.
cl::Paths OffsetClean(const cl::Paths& polygons, double delta_um, double arc_tolerance_um);

// The bead or band of a road: its points swept by a disc (a segment across, for kButt ends) of
// radius `radius_um`.
cl::Paths Sweep(const Road& road, double radius_um, double arc_tolerance_um, Ends ends);

// The area centroid of the outer rings of `polygons`, in millimetres.
slicer::Point2 CentroidMm(const cl::Paths& polygons);

cl::Paths Union(const cl::Paths& polygons);
// The union of many polygon sets, merged pairwise in a balanced tree: Clipper's sweep is slow on
// many overlapping inputs at once (concentric loops), fast on two merged shapes at a time.
cl::Paths UnionAll(std::vector<cl::Paths> sets);
cl::Paths Difference(const cl::Paths& a, const cl::Paths& b);
cl::Paths Intersection(const cl::Paths& a, const cl::Paths& b);

// Net area (outer rings minus holes) in square millimetres.
double AreaMm2(const cl::Paths& polygons);
// Total ring length in millimetres.
double LengthMm(const cl::Paths& polygons);

inline GridPoint ToGridPoint(const cl::IntPoint& p) { return {p.X, p.Y}; }
inline cl::IntPoint ToIntPoint(GridPoint p) { return {p.x, p.y}; }

}  // namespace fdm::roads::internal
