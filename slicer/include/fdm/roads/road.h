// Roads: the beads an FDM head lays. A road is a polyline on the machine grid with the width it
// is commanded at and the flow that lays it; a layer's roads are grouped by island (one connected
// piece of the layer: an outer contour with its holes).
//
// Every road carries two widths. `width_mm` is the bead as commanded (what the flow model's
// FlowRate was asked for); `pitch_mm` is its cross-section divided by the layer thickness, the
// width of the rectangle of equal area. Roads are laid side by side `pitch` apart, so the round
// sides of neighbouring beads fill each other's gaps and the volume laid per unit area is the
// layer thickness. Footprints: the bead (points swept by a disc of diameter width) stays inside
// its region; the bands of diameter pitch of two roads do not overlap.
//
// Thread-safety: value types.
#pragma once

#include <cstdint>
#include <string_view>
#include <vector>

#include "fdm/roads/grid.h"
#include "fdm/slicer/geometry2d.h"

namespace fdm::roads {

enum class RoadKind : uint8_t {
  kPerimeter,  // a loop along the contour, offset inward
  kFill,       // contour-style loops or raster lines inside the perimeters
  kGapFill,    // a narrower road in a gap too narrow for the standard width
};

std::string_view RoadKindName(RoadKind kind);  // "perimeter", "fill", "gap fill"

struct Road {
  RoadKind kind = RoadKind::kFill;
  bool closed = false;            // a loop: points.back() == points.front()
  std::vector<GridPoint> points;  // at least two
  double width_mm = 0.0;          // the commanded bead width
  double pitch_mm = 0.0;          // cross-section / thickness (see the file comment)
  double flow_mm3_per_s = 0.0;    // the flow model's answer for (thickness, width)

  double LengthMm() const;
  // Cross-section times length, in cubic millimetres, for a layer of `thickness_mm`.
  double VolumeMm3(double thickness_mm) const { return pitch_mm * thickness_mm * LengthMm(); }
};

// A piece of a layer narrower than the narrowest calibrated road: no road can lay it, so it is
// reported rather than dropped. `width_mm` is an estimate: the width of the rectangle with the
// piece's area and perimeter.
struct Sliver {
  double area_mm2 = 0.0;
  slicer::Point2 centroid_mm;
  double width_mm = 0.0;
};

// One connected piece of a layer and its roads, in the order they were made: perimeters from the
// outside in, then fill, then gap fill. road_order.h decides the order they are laid in.
struct Island {
  std::vector<Road> roads;
  slicer::Box2 bounds_mm;
  double area_mm2 = 0.0;
};

// The roads of one layer of one region.
struct LayerRoads {
  double thickness_mm = 0.0;
  int layer_number = 0;  // the number that decided the raster direction and the seam
  std::vector<Island> islands;
  std::vector<Sliver> slivers;         // pieces at or above the report threshold
  double sliver_area_mm2 = 0.0;        // every piece no road reaches, reported or not
  double area_mm2 = 0.0;               // the layer's area after snapping to the grid
  uint32_t open_contours_skipped = 0;  // open polylines (holes in the mesh) have no inside
};

}  // namespace fdm::roads
