#include "fdm/roads/road_checks.h"

#include "clipper_paths.h"

namespace fdm::roads {
namespace {

namespace in = internal;
using in::cl::Paths;

constexpr double kArcUm = 0.5;

// The area where the bands of `roads` (radius pitch / 2 - tolerance) overlap: the sum of their
// areas minus the area of their union.
double OverlapMm2(const std::vector<const Road*>& roads, double tolerance_um) {
  double sum = 0.0;
  std::vector<Paths> all;
  for (const Road* r : roads) {
    Paths band =
        in::Sweep(*r, r->pitch_mm * kGridPerMm / 2 - tolerance_um, kArcUm, in::Ends::kButt);
    sum += in::AreaMm2(band);
    all.push_back(std::move(band));
  }
  const double u = in::AreaMm2(in::UnionAll(std::move(all)));
  return std::max(0.0, sum - u);
}

}  // namespace

RoadCheck CheckLayerRoads(std::span<const slicer::Contour> contours, const LayerRoads& roads,
                          Length tolerance) {
  RoadCheck check;
  const double tol_um = tolerance.mm() * kGridPerMm;
  const Paths region = in::ContoursToPaths(contours, nullptr);
  check.area_mm2 = in::AreaMm2(region);
  check.boundary_mm = in::LengthMm(region);
  std::vector<Paths> bead_sets;
  std::vector<const Road*> all, perimeters;
  for (const Island& island : roads.islands) {
    for (const Road& r : island.roads) {
      bead_sets.push_back(in::Sweep(r, r.width_mm * kGridPerMm / 2, kArcUm, in::Ends::kRound));
      all.push_back(&r);
      if (r.kind == RoadKind::kPerimeter) perimeters.push_back(&r);
    }
  }
  const Paths beads = in::UnionAll(std::move(bead_sets));
  check.outside_mm2 = in::AreaMm2(in::Difference(beads, in::Offset(region, tol_um, kArcUm)));
  check.uncovered_mm2 = in::AreaMm2(in::Difference(region, beads));
  check.overlap_mm2 = OverlapMm2(all, tol_um);
  check.perimeter_overlap_mm2 = OverlapMm2(perimeters, tol_um);
  return check;
}

namespace {
double WidestPitchMm(const LayerRoads& roads) {
  double pitch_mm = 0.0;
  for (const Island& island : roads.islands) {
    for (const Road& r : island.roads) pitch_mm = std::max(pitch_mm, r.pitch_mm);
  }
  return pitch_mm;
}
}  // namespace

double CoverageBoundMm2(const LayerRoads& roads, const RoadCheck& check) {
  return roads.sliver_area_mm2 + check.boundary_mm * WidestPitchMm(roads) / 6.0;
}

double OverlapBoundMm2(const LayerRoads& roads, const RoadCheck& check) {
  return check.boundary_mm * WidestPitchMm(roads) / 4.0;
}

}  // namespace fdm::roads
