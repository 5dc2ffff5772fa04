#include "clipper_contour.h"

#include <cmath>

namespace fdm::slicer::internal {

ClipperLib::Path ToClipperPath(const Contour& contour, double units_per_mm) {
  ClipperLib::Path path;
  path.reserve(contour.points.size());
  for (const Point2& p : contour.points) {
    const ClipperLib::IntPoint q{std::llround(p.x * units_per_mm),
                                 std::llround(p.y * units_per_mm)};
    if (path.empty() || !(path.back() == q)) path.push_back(q);
  }
  while (path.size() > 1 && path.back() == path.front()) path.pop_back();
  return path;
}

ClipperLib::Paths ToClipperPaths(std::span<const Contour> contours, double units_per_mm,
                                 uint32_t* open_skipped) {
  ClipperLib::Paths paths;
  paths.reserve(contours.size());
  for (const Contour& c : contours) {
    if (!c.closed) {
      if (open_skipped) ++*open_skipped;
      continue;
    }
    ClipperLib::Path path = ToClipperPath(c, units_per_mm);
    if (path.size() >= 3) paths.push_back(std::move(path));
  }
  return paths;
}

std::vector<Contour> FromClipperPaths(const ClipperLib::Paths& paths, double units_per_mm,
                                      uint32_t shell, double max_abs_nz) {
  std::vector<Contour> out;
  for (const ClipperLib::Path& path : paths) {
    if (path.size() < 3) continue;
    Contour c;
    c.shell = shell;
    c.max_abs_nz = max_abs_nz;
    c.points.reserve(path.size());
    for (const ClipperLib::IntPoint& p : path) {
      c.points.push_back(
          {static_cast<double>(p.X) / units_per_mm, static_cast<double>(p.Y) / units_per_mm});
    }
    c.area_mm2 = SignedArea(c.points);
    c.bounds = BoundsOf(c.points);
    if (c.area_mm2 != 0.0) out.push_back(std::move(c));
  }
  return out;
}

}  // namespace fdm::slicer::internal
