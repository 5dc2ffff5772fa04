// Helpers shared by the roads tests: contours from polygons, and the default calibrated flow
// model (the P400/T12 curves calibdb starts every database with).
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <numbers>
#include <vector>

#include "fdm/calibdb/defaults.h"
#include "fdm/calibdb/stored_flow_model.h"
#include "fdm/roads/road_checks.h"
#include "fdm/slicer/plane_slicer.h"

namespace fdm::roads::testing {

inline constexpr double kIn = 25.4;

// A closed contour through `points` (counter-clockwise: an outer; clockwise: a hole).
inline slicer::Contour Polygon(std::vector<slicer::Point2> points) {
  slicer::Contour c;
  c.points = std::move(points);
  c.area_mm2 = slicer::SignedArea(c.points);
  c.bounds = slicer::BoundsOf(c.points);
  return c;
}

inline slicer::Contour Rectangle(double x0, double y0, double x1, double y1, bool hole = false) {
  std::vector<slicer::Point2> p = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
  if (hole) std::reverse(p.begin(), p.end());
  return Polygon(std::move(p));
}

inline slicer::Contour Circle(double cx, double cy, double r, int n, bool hole = false) {
  std::vector<slicer::Point2> p;
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * std::numbers::pi * i / n;
    p.push_back({cx + r * std::cos(a), cy + r * std::sin(a)});
  }
  if (hole) std::reverse(p.begin(), p.end());
  return Polygon(std::move(p));
}

// The default profile's flow model; fails the test (and returns null) if it cannot be made.
inline std::unique_ptr<calibdb::StoredFlowModel> DefaultModel() {
  auto m =
      calibdb::StoredFlowModel::FromCurves(calibdb::kDefaultProfileName, calibdb::DefaultCurves());
  if (!m) {
    ADD_FAILURE() << m.error().ToString();
    return nullptr;
  }
  return std::move(*m);
}

// Applies the guarantees of layer_roads.h to one layer and prints its figures on failure.
inline void ExpectGuarantees(const std::vector<slicer::Contour>& contours, const LayerRoads& l,
                             const char* what) {
  const RoadCheck c = CheckLayerRoads(contours, l);
  const double bound = CoverageBoundMm2(l, c), overlap_bound = OverlapBoundMm2(l, c);
  SCOPED_TRACE(::testing::Message()
               << what << ": area " << c.area_mm2 << " mm2, outside " << c.outside_mm2
               << ", uncovered " << c.uncovered_mm2 << " (bound " << bound << "), overlap "
               << c.overlap_mm2 << " (bound " << overlap_bound << ")");
  // Outside by at most 1 um along the contours; perimeters overlapping by at most 1 um.
  EXPECT_LE(c.outside_mm2, 1e-3 * c.boundary_mm);
  EXPECT_LE(c.uncovered_mm2, bound);
  EXPECT_LE(c.overlap_mm2, overlap_bound);
  EXPECT_LE(c.perimeter_overlap_mm2, 1e-3 * c.boundary_mm);
}

// The sum of the volumes of a layer's roads, cubic millimetres.
inline double VolumeMm3(const LayerRoads& l) {
  double v = 0.0;
  for (const Island& i : l.islands) {
    for (const Road& r : i.roads) v += r.VolumeMm3(l.thickness_mm);
  }
  return v;
}

}  // namespace fdm::roads::testing
