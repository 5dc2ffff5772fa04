// Turning one layer of one region into roads (thesis: roads laid with the flow calibrated for the
// region's thickness).
//
// The layer's contours are snapped to the machine grid (grid.h) and joined into islands (an outer
// contour with its holes, by the non-zero rule, so a part inside a void is an island of its own).
// In each island, with w the standard road width for the thickness and p its pitch (the flow
// model's cross-section over the thickness, rounded to the grid):
//
// - perimeters: loop k is the island offset inward by w/2 + k p in one offset (round joins,
//   Clipper), so the outer bead's edge lies on the contour and neighbouring loops sit one pitch
//   apart; a piece of the offset that holds no disc of half a pitch gets no loop (it would be
//   laid twice) and is left to the gap fill; each loop starts at its seam, the vertex farthest
//   in a direction that turns by the golden angle from one layer number to the next, so seams
//   do not stack;
// - fill: contour style continues the loops to the centre; raster style lays parallel roads one
//   pitch apart on a grid fixed to the build (so neighbouring islands and regions share it),
//   along x on even layer numbers and along y on odd ones, clipped to the inside of the last
//   perimeter;
// - gap fill: what the fill leaves uncovered and is at least as wide as the pitch of the
//   narrowest calibrated road gets a road of the width (inside the calibrated range) that fills
//   it, or loops of the standard width when it is wider; each gap road is kept only when its bead
//   stays inside the island and its band does not overlap another road's;
// - slivers: the parts of the island that a bead of the narrowest calibrated width cannot reach
//   (the island minus its morphological opening by that bead) are measured; pieces of at least
//   RoadOptions::sliver_report_mm2 are listed with their place.
//
// Every road's flow is the FlowModel's answer for (thickness, its width); nothing else sets it.
// The guarantees are checked by road_checks.h: beads inside the island within 1 um, bands of
// different roads not overlapping, and the uncovered area within CoverageBoundMm2.
//
// Thread-safety: pure; concurrent calls are safe when the FlowModel allows concurrent calls.
#pragma once

#include <span>

#include "fdm/common/result.h"
#include "fdm/common/units.h"
#include "fdm/roads/road.h"
#include "fdm/roads/road_options.h"
#include "fdm/slicer/flow_model.h"
#include "fdm/slicer/plane_slicer.h"

namespace fdm::roads {

// The roads of a layer of `thickness` with these contours. `layer_number` picks the raster
// direction (its parity) and the seam direction. NotFound when the thickness is not calibrated;
// OutOfRange when the road width is outside the calibrated range at that thickness (the message
// names both); InvalidArgument for invalid options.
Result<LayerRoads> PlanLayerRoads(std::span<const slicer::Contour> contours, Length thickness,
                                  const slicer::FlowModel& flow, const RoadOptions& options,
                                  int layer_number);

}  // namespace fdm::roads
