#include "fdm/slicer/contour_union.h"

#include <clipper.hpp>

#include <algorithm>
#include <cmath>

#include "clipper_contour.h"

namespace fdm::slicer {
namespace {

constexpr double kScale = 1e6;  // Clipper works in integers: nanometres

}  // namespace

std::vector<Contour> UniteContours(const std::vector<Contour>& contours) {
  ClipperLib::Paths paths;
  std::vector<Contour> out;
  uint32_t shell = mesh::kNoShell;
  double max_abs_nz = 0.0;
  for (const Contour& c : contours) {
    if (!c.closed) {
      out.push_back(c);
      continue;
    }
    if (shell == mesh::kNoShell) shell = c.shell;
    max_abs_nz = std::max(max_abs_nz, c.max_abs_nz);
    paths.push_back(internal::ToClipperPath(c, kScale));
  }
  ClipperLib::Clipper clipper;
  clipper.AddPaths(paths, ClipperLib::ptSubject, true);
  ClipperLib::Paths united;
  clipper.Execute(ClipperLib::ctUnion, united, ClipperLib::pftPositive, ClipperLib::pftPositive);
  for (const ClipperLib::Path& path : united) {
    if (path.size() < 3) continue;
    Contour c;
    c.shell = shell;
    c.max_abs_nz = max_abs_nz;
    c.points.reserve(path.size());
    for (const ClipperLib::IntPoint& p : path) {
      c.points.push_back({static_cast<double>(p.X) / kScale, static_cast<double>(p.Y) / kScale});
    }
    c.area_mm2 = SignedArea(c.points);
    c.bounds = BoundsOf(c.points);
    if (c.area_mm2 != 0.0) out.push_back(std::move(c));
  }
  return out;
}

}  // namespace fdm::slicer
