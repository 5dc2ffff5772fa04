#include "fdm/roads/layer_roads.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "clipper_paths.h"
#include "fdm/roads/road_checks.h"

namespace fdm::roads {
namespace {

using internal::cl::IntPoint;
using internal::cl::Path;
using internal::cl::Paths;
namespace in = internal;

constexpr double kGoldenAngle = std::numbers::pi * (3.0 - 2.23606797749979);  // 137.5 degrees
constexpr int kMaxLoopsPerIsland = 100000;
constexpr double kBandArcUm = 5.0;  // arcs of the bands that find gaps

// What one road width means at the layer's thickness.
struct Bead {
  double width_um = 0.0;
  double pitch_um = 0.0;  // exact: cross-section / thickness
  double flow_mm3_per_s = 0.0;
};

Result<Bead> BeadFor(const slicer::FlowModel& flow, Length thickness, Length width) {
  Result<double> q = flow.FlowRate(thickness, width);
  if (!q) {
    return q.error().WithContext("road width " + FormatLength(width, LengthUnit::kMillimetre) +
                                 " at layer " + FormatLength(thickness, LengthUnit::kMillimetre));
  }
  const double v = flow.HeadSpeedMmPerS();
  const double pitch_mm = *q / (v * thickness.mm());
  if (!(pitch_mm > 0.0) || pitch_mm > width.mm() * 1.5) {
    return Status::DataError(
        "the flow model gives a road of " + FormatLength(width, LengthUnit::kMillimetre) +
        " at layer " + FormatLength(thickness, LengthUnit::kMillimetre) + " a cross-section of " +
        std::to_string(pitch_mm * thickness.mm()) + " mm2, which no bead of that width has");
  }
  return Bead{width.mm() * kGridPerMm, pitch_mm * kGridPerMm, *q};
}

Road MakeRoad(RoadKind kind, const Bead& bead, bool closed) {
  Road r;
  r.kind = kind;
  r.closed = closed;
  r.width_mm = bead.width_um * kGridMm;
  r.pitch_mm = bead.pitch_um * kGridMm;
  r.flow_mm3_per_s = bead.flow_mm3_per_s;
  return r;
}

// A closed ring as a loop road starting at vertex `start`.
Road LoopRoad(const Path& ring, size_t start, RoadKind kind, const Bead& bead) {
  Road r = MakeRoad(kind, bead, true);
  r.points.reserve(ring.size() + 1);
  for (size_t i = 0; i < ring.size(); ++i) {
    r.points.push_back(in::ToGridPoint(ring[(start + i) % ring.size()]));
  }
  r.points.push_back(r.points.front());
  return r;
}

// The vertex farthest in direction `angle`: the seam of a loop.
size_t SeamVertex(const Path& ring, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  size_t best = 0;
  double best_d = -INFINITY;
  for (size_t i = 0; i < ring.size(); ++i) {
    const double d = static_cast<double>(ring[i].X) * c + static_cast<double>(ring[i].Y) * s;
    if (d > best_d + 1e-9) {
      best_d = d;
      best = i;
    }
  }
  return best;
}

void AddLoops(const Paths& rings, RoadKind kind, const Bead& bead, double seam_angle,
              std::vector<Road>& out) {
  for (const Path& ring : rings) {
    if (ring.size() < 3) continue;
    out.push_back(LoopRoad(ring, SeamVertex(ring, seam_angle), kind, bead));
  }
}

// Parallel roads `pitch_um` apart inside `area`, along x (or along y when `along_y`), on a grid
// of lines fixed to the build: line j lies at j * pitch + pitch / 2.
void AddRaster(const Paths& area, int64_t pitch_um, bool along_y, const Bead& bead,
               std::vector<Road>& out) {
  if (area.empty()) return;
  // Along y: rotate by -90 degrees, (x, y) -> (y, -x), lay along x, rotate back.
  Paths rotated = area;
  if (along_y) {
    for (Path& p : rotated) {
      for (IntPoint& q : p) q = IntPoint(q.Y, -q.X);
    }
  }
  int64_t x0 = INT64_MAX, x1 = INT64_MIN, y0 = INT64_MAX, y1 = INT64_MIN;
  for (const Path& p : rotated) {
    for (const IntPoint& q : p) {
      x0 = std::min<int64_t>(x0, q.X);
      x1 = std::max<int64_t>(x1, q.X);
      y0 = std::min<int64_t>(y0, q.Y);
      y1 = std::max<int64_t>(y1, q.Y);
    }
  }
  const int64_t half = pitch_um / 2;
  auto floor_div = [](int64_t a, int64_t b) {
    return a / b - ((a % b != 0) && ((a < 0) != (b < 0)));
  };
  const int64_t j0 = floor_div(y0 - half, pitch_um), j1 = floor_div(y1 - half, pitch_um) + 1;
  Paths lines;
  for (int64_t j = j0; j <= j1; ++j) {
    const int64_t y = j * pitch_um + half;
    if (y <= y0 || y >= y1) continue;
    lines.push_back({IntPoint(x0 - 10, y), IntPoint(x1 + 10, y)});
  }
  in::cl::Clipper c;
  c.AddPaths(lines, in::cl::ptSubject, false);
  c.AddPaths(rotated, in::cl::ptClip, true);
  in::cl::PolyTree tree;
  c.Execute(in::cl::ctIntersection, tree, in::cl::pftNonZero, in::cl::pftNonZero);
  Paths segments;
  in::cl::OpenPathsFromPolyTree(tree, segments);
  // Bottom to top, left to right: the order the naive laying would use.
  for (Path& s : segments) {
    if (s.size() < 2) continue;
    if (s.front().X > s.back().X) std::reverse(s.begin(), s.end());
  }
  std::sort(segments.begin(), segments.end(), [](const Path& a, const Path& b) {
    if (a.empty() || b.empty()) return a.size() < b.size();
    return a.front().Y != b.front().Y ? a.front().Y < b.front().Y : a.front().X < b.front().X;
  });
  for (const Path& s : segments) {
    if (s.size() < 2) continue;
    const double len = std::hypot(static_cast<double>(s.back().X - s.front().X),
                                  static_cast<double>(s.back().Y - s.front().Y));
    if (len < 2.0) continue;
    Road r = MakeRoad(RoadKind::kFill, bead, false);
    for (const IntPoint& q : s) {
      r.points.push_back(along_y ? GridPoint{-q.Y, q.X} : GridPoint{q.X, q.Y});
    }
    out.push_back(std::move(r));
  }
}

// One side of a thin ring, from one end of its longest extent to the other: the centre line of
// the strip the ring was eroded from.
std::vector<GridPoint> ThinRingCentreLine(const Path& ring) {
  auto far_from = [&](size_t from) {
    size_t best = from;
    double best_d = -1.0;
    for (size_t i = 0; i < ring.size(); ++i) {
      const double d = std::hypot(static_cast<double>(ring[i].X - ring[from].X),
                                  static_cast<double>(ring[i].Y - ring[from].Y));
      if (d > best_d) {
        best_d = d;
        best = i;
      }
    }
    return best;
  };
  const size_t a = far_from(0);
  const size_t b = far_from(a);
  std::vector<GridPoint> line;
  for (size_t i = a;; i = (i + 1) % ring.size()) {
    line.push_back(in::ToGridPoint(ring[i]));
    if (i == b) break;
  }
  return line;
}

// The width of the rectangle with the area and perimeter of `polygons`: a strip's mean width.
double StripWidthMm(const Paths& polygons) {
  const double a = in::AreaMm2(polygons), p = in::LengthMm(polygons);
  return (p / 2 - std::sqrt(std::max(0.0, p * p / 4 - 4 * a))) / 2;
}

// Whether any part of `polygons` survives an inward offset of `d_um`.
bool Holds(const Paths& polygons, double d_um, double arc_um) {
  return in::AreaMm2(in::Offset(polygons, -d_um, arc_um)) > 0.0;
}

// Perimeter loop k of `polygons`: offset inward by first + k pitch in one step (one rounding to
// the grid, so regions with the same contour get the same loop), keeping only the pieces that
// hold a disc of half a pitch: a loop around a thinner piece would lay it twice.
Paths PerimeterRing(const Paths& polygons, double first_um, double pitch_um, int k, double arc_um) {
  Paths kept;
  for (Paths& piece : in::Islands(in::Offset(polygons, -(first_um + k * pitch_um), arc_um))) {
    if (!Holds(piece, pitch_um / 2 - 1.0, arc_um)) continue;
    for (Path& p : piece) kept.push_back(std::move(p));
  }
  return kept;
}

struct GapContext {
  const slicer::FlowModel& flow;
  Length thickness;
  const Bead& standard;
  double min_pitch_um;
  double arc_um;
  double seam_angle;
};

// Roads for the uncovered pieces of an island wide enough for a calibrated bead. `covered` is
// the union of the bands laid so far; `island` bounds every bead.
void AddGapFill(const GapContext& g, const Paths& island, const Paths& uncovered, Paths& covered,
                std::vector<Road>& out) {
  const double r_min = g.min_pitch_um / 2 - 1.0;
  for (const Paths& piece : in::Islands(uncovered)) {
    // A piece that cannot hold a disc of the narrowest band (too small a box or area; most are
    // the cusps at the ends of raster roads) is skipped before the offset that would tell.
    int64_t x0 = INT64_MAX, x1 = INT64_MIN, y0 = INT64_MAX, y1 = INT64_MIN;
    for (const IntPoint& q : piece.front()) {
      x0 = std::min<int64_t>(x0, q.X);
      x1 = std::max<int64_t>(x1, q.X);
      y0 = std::min<int64_t>(y0, q.Y);
      y1 = std::max<int64_t>(y1, q.Y);
    }
    if (x1 - x0 < 2 * r_min || y1 - y0 < 2 * r_min ||
        in::AreaMm2(piece) * kGridPerMm * kGridPerMm < std::numbers::pi * r_min * r_min) {
      continue;
    }
    if (!Holds(piece, r_min, g.arc_um)) continue;
    std::vector<Road> made;
    const double mean_um = StripWidthMm(piece) * kGridPerMm;
    if (mean_um >= 2.0 * g.standard.pitch_um) {
      // Wide: loops of the standard bead, to the centre, each the one before offset a pitch.
      Paths rings = in::Offset(piece, -g.standard.pitch_um / 2, g.arc_um);
      for (int k = 0; k < kMaxLoopsPerIsland && !rings.empty(); ++k) {
        AddLoops(rings, RoadKind::kGapFill, g.standard, g.seam_angle, made);
        rings = in::OffsetClean(rings, -std::round(g.standard.pitch_um), g.arc_um);
      }
    } else {
      // Narrower: a strip. Its band is as wide as the strip is on average (StripWidthMm), at most
      // the widest bead it holds and at least the narrowest calibrated one; the road runs along the
      // strip's centre line, found by eroding the strip to a thin ring and taking one side of it
      // from end to end.
      double lo = g.min_pitch_um / 2 - 1.0, hi = g.standard.pitch_um;
      for (int i = 0; i < 10; ++i) {
        const double mid = 0.5 * (lo + hi);
        (Holds(piece, mid, g.arc_um) ? lo : hi) = mid;
      }
      const double pitch_um =
          std::max(g.min_pitch_um, std::min({2.0 * (lo - 2.0), mean_um, g.standard.pitch_um}));
      const double v = g.flow.HeadSpeedMmPerS();
      Result<Length> w = g.flow.RoadWidth(g.thickness, pitch_um * kGridMm * g.thickness.mm() * v);
      if (!w) continue;
      Result<Bead> bead = BeadFor(g.flow, g.thickness, *w);
      if (!bead) continue;
      for (const Path& ring : in::Offset(piece, -(pitch_um / 2 + 1.0), g.arc_um)) {
        if (ring.size() < 2) continue;
        Road r = MakeRoad(RoadKind::kGapFill, *bead, false);
        r.points = ThinRingCentreLine(ring);
        if (r.points.size() >= 2 && r.LengthMm() > 0.002) made.push_back(std::move(r));
      }
    }
    for (Road& r : made) {
      // Keep a gap road only when its bead stays in the island and its band overlaps no other.
      const Paths bead = in::Sweep(r, r.width_mm * kGridPerMm / 2, g.arc_um, in::Ends::kRound);
      const double outside = in::AreaMm2(in::Difference(bead, in::Offset(island, 1.0, g.arc_um)));
      const Paths band = in::Sweep(r, r.pitch_mm * kGridPerMm / 2 - 1.0, g.arc_um, in::Ends::kButt);
      const double overlap = in::AreaMm2(in::Intersection(band, covered));
      // The bead may leave the island by 1 um along its length; its band may lie on others' by
      // a tenth of its area (a strip is not everywhere as wide as it is on average).
      if (outside > 0.001 * r.LengthMm() || overlap > 0.1 * in::AreaMm2(band)) continue;
      Paths grown = covered;
      for (Path& p : in::Sweep(r, r.pitch_mm * kGridPerMm / 2 + 1.0, g.arc_um, in::Ends::kButt)) {
        grown.push_back(std::move(p));
      }
      covered = in::Union(grown);
      out.push_back(std::move(r));
    }
  }
}

// The pieces of `island` that a bead of `min_width_um` cannot reach.
void MeasureSlivers(const Paths& island, double min_width_um, double arc_um, double report_mm2,
                    LayerRoads& layer) {
  const Paths opened =
      in::Offset(in::Offset(island, -min_width_um / 2, arc_um), min_width_um / 2, arc_um);
  const Paths rest = in::Difference(island, opened);
  for (const Paths& piece : in::Islands(rest)) {
    const double area = in::AreaMm2(piece);
    if (!(area > 0.0)) continue;
    layer.sliver_area_mm2 += area;
    if (area < report_mm2) continue;
    Sliver s;
    s.area_mm2 = area;
    s.centroid_mm = in::CentroidMm(piece);
    s.width_mm = StripWidthMm(piece);
    layer.slivers.push_back(s);
  }
}

}  // namespace

Result<LayerRoads> PlanLayerRoads(std::span<const slicer::Contour> contours, Length thickness,
                                  const slicer::FlowModel& flow, const RoadOptions& options,
                                  int layer_number) {
  FDM_RETURN_IF_ERROR(Validate(options));
  FDM_ASSIGN_OR_RETURN(const slicer::WidthRange range, flow.RoadWidthRange(thickness));
  FDM_ASSIGN_OR_RETURN(const Bead bead, BeadFor(flow, thickness, RoadWidthFor(options, thickness)));
  FDM_ASSIGN_OR_RETURN(const Bead narrowest, BeadFor(flow, thickness, range.min));
  const double arc_um = options.arc_tolerance.mm() * kGridPerMm;
  const double pitch_um = std::max(1.0, std::round(bead.pitch_um));
  const double seam_angle = kGoldenAngle * layer_number;

  LayerRoads layer;
  layer.thickness_mm = thickness.mm();
  layer.layer_number = layer_number;
  const Paths region = in::ContoursToPaths(contours, &layer.open_contours_skipped);
  layer.area_mm2 = in::AreaMm2(region);
  const GapContext gap{flow, thickness, bead, narrowest.pitch_um, arc_um, seam_angle};

  for (const Paths& island_paths : in::Islands(region)) {
    Island island;
    island.area_mm2 = in::AreaMm2(island_paths);
    for (const IntPoint& q : island_paths.front()) {
      island.bounds_mm.Add(slicer::Point2{q.X * kGridMm, q.Y * kGridMm});
    }
    // Loop k sits w/2 + k p inside the contour; pieces too thin for a loop are left to the gap
    // fill.
    auto ring = [&](int k) {
      return PerimeterRing(island_paths, bead.width_um / 2, pitch_um, k, arc_um);
    };
    int k = 0;
    for (; k < options.perimeters; ++k) {
      Paths rings = ring(k);
      if (rings.empty()) break;
      AddLoops(rings, RoadKind::kPerimeter, bead, seam_angle, island.roads);
    }
    if (k == options.perimeters) {
      if (options.fill == FillStyle::kContour) {
        // Fill loops are not opened: a narrow part is laid by its loop on both sides (the bands
        // overlap there, which road_checks.h bounds) rather than left to gap fill. Each loop is
        // the one before offset by a pitch: one deep offset of a finely divided contour makes a
        // spike at every vertex, which Clipper then untangles slowly.
        Paths rings = in::Offset(island_paths, -(bead.width_um / 2 + k * pitch_um), arc_um);
        for (int j = 0; j < kMaxLoopsPerIsland && !rings.empty(); ++j) {
          AddLoops(rings, RoadKind::kFill, bead, seam_angle, island.roads);
          rings = in::OffsetClean(rings, -pitch_um, arc_um);
        }
      } else {
        // Raster roads end on the inner edge of the last perimeter's band, so their bands (as
        // long as the roads, a pitch wide) meet it where the edge is square to them.
        const double edge_um = bead.width_um / 2 + (k - 0.5) * pitch_um;
        AddRaster(in::Offset(island_paths, -edge_um, arc_um), static_cast<int64_t>(pitch_um),
                  layer_number % 2 != 0, bead, island.roads);
      }
    }
    if (options.gap_fill) {
      // Bands 1 um wider than laid, so that neighbours merge instead of leaving slivers of
      // rounding between them.
      std::vector<Paths> bands;
      for (const Road& r : island.roads) {
        // Coarser arcs than the roads' own: this only finds gaps, which are wider than that.
        bands.push_back(in::Sweep(r, pitch_um / 2 + 1.0, kBandArcUm, in::Ends::kButt));
      }
      // Concentric loops are joined pairwise (UnionAll); raster bands in one sweep.
      Paths covered;
      if (options.fill == FillStyle::kContour) {
        covered = in::UnionAll(std::move(bands));
      } else {
        for (Paths& b : bands) covered.insert(covered.end(), b.begin(), b.end());
        covered = in::Union(covered);
      }
      // The bands reach to (w - p) / 2 inside the contour: the round outer side of the beads.
      const Paths reach = in::Offset(island_paths, -(bead.width_um - bead.pitch_um) / 2, arc_um);
      AddGapFill(gap, island_paths, in::Difference(reach, covered), covered, island.roads);
    }
    MeasureSlivers(island_paths, range.min.mm() * kGridPerMm, arc_um, options.sliver_report_mm2,
                   layer);
    layer.islands.push_back(std::move(island));
  }
  return layer;
}

}  // namespace fdm::roads
