#include "clipper_paths.h"

#include <algorithm>
#include <cmath>

#include "../slicer/clipper_contour.h"

namespace fdm::roads::internal {
namespace {

constexpr double kCleanDistanceUm = 1.0;

void CollectIslands(const cl::PolyNode& node, std::vector<cl::Paths>& out) {
  for (const cl::PolyNode* child : node.Childs) {
    // Children of the root and of holes are outer rings.
    cl::Paths island{child->Contour};
    for (const cl::PolyNode* hole : child->Childs) {
      island.push_back(hole->Contour);
      CollectIslands(*hole, out);
    }
    out.push_back(std::move(island));
  }
}

cl::Paths Boolean(cl::ClipType type, const cl::Paths& a, const cl::Paths& b) {
  cl::Clipper c;
  c.AddPaths(a, cl::ptSubject, true);
  if (!b.empty()) c.AddPaths(b, cl::ptClip, true);
  cl::Paths out;
  c.Execute(type, out, cl::pftNonZero, cl::pftNonZero);
  return out;
}

}  // namespace

cl::Paths ContoursToPaths(std::span<const slicer::Contour> contours, uint32_t* open_skipped) {
  cl::Paths region = Union(slicer::internal::ToClipperPaths(contours, kGridPerMm, open_skipped));
  // Points within 1 um of the line through their neighbours add nothing the grid can hold, and
  // every inward offset pays for each of them (Clipper joins each vertex through a spike).
  cl::CleanPolygons(region, kCleanDistanceUm);
  std::erase_if(region, [](const cl::Path& p) { return p.size() < 3; });
  return region;
}

std::vector<cl::Paths> Islands(const cl::Paths& polygons) {
  cl::Clipper c;
  c.AddPaths(polygons, cl::ptSubject, true);
  cl::PolyTree tree;
  c.Execute(cl::ctUnion, tree, cl::pftNonZero, cl::pftNonZero);
  std::vector<cl::Paths> out;
  CollectIslands(tree, out);
  return out;
}

cl::Paths Offset(const cl::Paths& polygons, double delta_um, double arc_tolerance_um) {
  cl::ClipperOffset o(2.0, arc_tolerance_um);
  o.AddPaths(polygons, cl::jtRound, cl::etClosedPolygon);
  cl::Paths out;
  o.Execute(out, delta_um);
  return out;
}

cl::Paths OffsetClean(const cl::Paths& polygons, double delta_um, double arc_tolerance_um) {
  cl::Paths out = Offset(polygons, delta_um, arc_tolerance_um);
  cl::CleanPolygons(out, 1.5);
  std::erase_if(out, [](const cl::Path& p) { return p.size() < 3; });
  return out;
}

cl::Paths Sweep(const Road& road, double radius_um, double arc_tolerance_um, Ends ends) {
  if (!road.closed && road.points.size() == 2 && ends == Ends::kButt) {
    // A straight band with square ends is a rectangle (raster roads): no offset needed.
    const GridPoint a = road.points[0], b = road.points[1];
    const double dx = static_cast<double>(b.x - a.x), dy = static_cast<double>(b.y - a.y);
    const double len = std::hypot(dx, dy);
    if (len > 0.0) {
      const cl::cInt nx = std::llround(-dy / len * radius_um);
      const cl::cInt ny = std::llround(dx / len * radius_um);
      cl::Path rect = {
          {a.x - nx, a.y - ny}, {b.x - nx, b.y - ny}, {b.x + nx, b.y + ny}, {a.x + nx, a.y + ny}};
      if (cl::Area(rect) < 0) std::reverse(rect.begin(), rect.end());
      return {rect};
    }
  }
  cl::Path path;
  path.reserve(road.points.size());
  for (GridPoint p : road.points) path.push_back(ToIntPoint(p));
  if (road.closed && path.size() > 1 && path.back() == path.front()) path.pop_back();
  cl::ClipperOffset o(2.0, arc_tolerance_um);
  o.AddPath(path, cl::jtRound,
            road.closed            ? cl::etClosedLine
            : ends == Ends::kRound ? cl::etOpenRound
                                   : cl::etOpenButt);
  cl::Paths out;
  o.Execute(out, radius_um);
  return out;
}

cl::Paths Union(const cl::Paths& polygons) { return Boolean(cl::ctUnion, polygons, {}); }
cl::Paths UnionAll(std::vector<cl::Paths> sets) {
  if (sets.empty()) return {};
  while (sets.size() > 1) {
    std::vector<cl::Paths> next;
    next.reserve(sets.size() / 2 + 1);
    for (size_t i = 0; i < sets.size(); i += 2) {
      if (i + 1 == sets.size()) {
        next.push_back(std::move(sets[i]));
        break;
      }
      cl::Paths both = std::move(sets[i]);
      both.insert(both.end(), sets[i + 1].begin(), sets[i + 1].end());
      next.push_back(Union(both));
    }
    sets = std::move(next);
  }
  return Union(sets.front());
}

cl::Paths Difference(const cl::Paths& a, const cl::Paths& b) {
  return Boolean(cl::ctDifference, a, b);
}
cl::Paths Intersection(const cl::Paths& a, const cl::Paths& b) {
  return Boolean(cl::ctIntersection, a, b);
}

double AreaMm2(const cl::Paths& polygons) {
  double a = 0.0;
  for (const cl::Path& p : polygons) a += cl::Area(p);
  return a * kGridMm * kGridMm;
}

slicer::Point2 CentroidMm(const cl::Paths& polygons) {
  double a = 0.0, cx = 0.0, cy = 0.0;
  for (const cl::Path& p : polygons) {
    for (size_t i = 0; i < p.size(); ++i) {
      const double x0 = static_cast<double>(p[i].X), y0 = static_cast<double>(p[i].Y);
      const double x1 = static_cast<double>(p[(i + 1) % p.size()].X);
      const double y1 = static_cast<double>(p[(i + 1) % p.size()].Y);
      const double cross = x0 * y1 - x1 * y0;
      a += cross;
      cx += (x0 + x1) * cross;
      cy += (y0 + y1) * cross;
    }
  }
  if (a == 0.0) return {};
  return {cx / (3.0 * a) * kGridMm, cy / (3.0 * a) * kGridMm};
}

double LengthMm(const cl::Paths& polygons) {
  double l = 0.0;
  for (const cl::Path& p : polygons) {
    for (size_t i = 0; i < p.size(); ++i) {
      const cl::IntPoint& a = p[i];
      const cl::IntPoint& b = p[(i + 1) % p.size()];
      l += std::hypot(static_cast<double>(a.X - b.X), static_cast<double>(a.Y - b.Y));
    }
  }
  return l * kGridMm;
}

}  // namespace fdm::roads::internal
