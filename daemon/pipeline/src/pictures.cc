#include "fdm/pipeline/pictures.h"

#include <fmt/format.h>

#include <iterator>

#include "fdm/common/units.h"
#include "fdm/slicer/plan_writers.h"

namespace fdm::pipeline {

std::string RoadsSvg(const MethodResult& m, size_t step_index) {
  const StepRoads& step = m.steps.at(step_index);
  slicer::Box2 box;
  for (const slicer::Region& r : m.plan.regions) {
    for (const slicer::Layer& l : r.layers) {
      for (const slicer::Contour& c : l.contours) box.Add(c.bounds);
    }
  }
  if (box.empty()) box.Add(slicer::Point2{0, 0});
  const double margin = 2.0, w = box.max.x - box.min.x + 2 * margin,
               h = box.max.y - box.min.y + 2 * margin;
  auto x = [&](int64_t um) { return um * 1e-3 - box.min.x + margin; };
  auto y = [&](int64_t um) { return box.max.y - um * 1e-3 + margin; };
  std::string out;
  auto put = std::back_inserter(out);
  fmt::format_to(put,
                 "<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 {:.3f} {:.3f}\" "
                 "width=\"{:.0f}mm\" height=\"{:.0f}mm\">\n",
                 w, h, w, h);
  fmt::format_to(put, "<title>z {:.4f} mm ({:.5f} in)", step.z_mm, step.z_mm / kMillimetresPerInch);
  for (const RoadGroup& g : step.groups) {
    fmt::format_to(put, ", {} roads of {:.4f} mm", g.ordered.roads.size(), g.thickness_mm);
  }
  out += "</title>\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  roads::GridPoint pos{0, 0};
  bool started = false;
  for (const RoadGroup& g : step.groups) {
    const std::string colour = slicer::ThicknessColour(g.thickness_mm, m.plan.params);
    for (const roads::LaidRoad& lr : g.ordered.roads) {
      const roads::Road& r = lr.road;
      if (started && !(pos == r.points.front())) {
        fmt::format_to(put,
                       "<line x1=\"{:.3f}\" y1=\"{:.3f}\" x2=\"{:.3f}\" y2=\"{:.3f}\" "
                       "stroke=\"#999\" stroke-width=\"0.05\" stroke-dasharray=\"0.3 0.3\"/>\n",
                       x(pos.x), y(pos.y), x(r.points.front().x), y(r.points.front().y));
      }
      fmt::format_to(put,
                     "<polyline fill=\"none\" stroke=\"{}\" stroke-opacity=\"0.7\" "
                     "stroke-linecap=\"round\" stroke-linejoin=\"round\" stroke-width=\"{:.3f}\" "
                     "points=\"",
                     colour, r.width_mm);
      for (const roads::GridPoint& p : r.points)
        fmt::format_to(put, "{:.3f},{:.3f} ", x(p.x), y(p.y));
      out += "\"/>\n";
      pos = r.points.back();
      started = true;
    }
  }
  out += "</svg>\n";
  return out;
}

}  // namespace fdm::pipeline
