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
  std::vector<Contour> closed = internal::FromClipperPaths(united, kScale, shell, max_abs_nz);
  out.insert(out.end(), std::make_move_iterator(closed.begin()),
             std::make_move_iterator(closed.end()));
  return out;
}

}  // namespace fdm::slicer
