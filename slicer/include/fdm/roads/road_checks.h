// Measuring a layer's roads against its contours: the guarantees layer_roads.h makes, as numbers.
// Used by the tests on every layer of the demo builds and by `fdmctl plan --check`.
//
// - outside: the area of the beads (each road's points swept by a disc of its width) outside the
//   island grown by `tolerance`;
// - uncovered: the area of the layer that no bead reaches;
// - overlap: the area where the bands (diameter: the pitch, shrunk by `tolerance`) of two roads
//   overlap, and the same among perimeters only.
//
// The stated bounds, with p the widest pitch of the layer and L the length of its contours:
// - CoverageBoundMm2: the slivers (what no calibrated bead reaches) plus a strip p / 6 wide
//   along L (the corners a round bead cannot fill, and the cusps between the ends of raster
//   roads and slanted edges);
// - OverlapBoundMm2: a strip p / 4 wide along L. Perimeters never overlap (perimeter_overlap is
//   zero within the tolerance); fill may lie on the last perimeter's band: the raster grid is
//   fixed to the build, so at an edge parallel to it the first road lies up to half a pitch on
//   the band (half a pitch short of it as often), and the square ends of raster roads cross
//   slanted edges.
//
// Thread-safety: pure.
#pragma once

#include <span>

#include "fdm/common/units.h"
#include "fdm/roads/road.h"
#include "fdm/slicer/plane_slicer.h"

namespace fdm::roads {

struct RoadCheck {
  double area_mm2 = 0.0;       // the layer, snapped to the grid
  double boundary_mm = 0.0;    // length of its contours
  double outside_mm2 = 0.0;    // beads outside the layer (beyond the tolerance)
  double uncovered_mm2 = 0.0;  // the layer where no bead reaches
  double overlap_mm2 = 0.0;    // bands of two roads overlapping
  double perimeter_overlap_mm2 = 0.0;
};

RoadCheck CheckLayerRoads(std::span<const slicer::Contour> contours, const LayerRoads& roads,
                          Length tolerance = Length::Mm(0.001));

// The bounds the uncovered and the overlapping area of `roads` stay within (file comment).
double CoverageBoundMm2(const LayerRoads& roads, const RoadCheck& check);
double OverlapBoundMm2(const LayerRoads& roads, const RoadCheck& check);

}  // namespace fdm::roads
