#include "fdm/pipeline/band_plan.h"

#include <fmt/format.h>

#include <cmath>

namespace fdm::pipeline {

Result<slicer::BuildPlan> PlanFromBands(const std::vector<slicer::Contour>& section,
                                        const std::vector<LayerBandSpec>& bands, double z0_mm) {
  if (bands.empty()) return Status::InvalidArgument("a band plan needs at least one band");
  if (section.empty()) return Status::InvalidArgument("a band plan needs a section to lay");
  constexpr double kTickMm = 1e-6;
  int64_t total_layers = 0;
  for (size_t b = 0; b < bands.size(); ++b) {
    const double h = bands[b].thickness.mm();
    if (bands[b].layers <= 0 || !(h > 0.0) || h > 10.0) {
      return Status::InvalidArgument(fmt::format(
          "band {}: {} layers of {:.4f} mm; give at least one layer of more than 0 and at most "
          "10 mm",
          b, bands[b].layers, h));
    }
    total_layers += bands[b].layers;
  }
  if (total_layers > 100000) {
    return Status::InvalidArgument(fmt::format("{} layers, more than 100000", total_layers));
  }
  slicer::BuildPlan plan;
  plan.z0_mm = z0_mm;
  plan.tick_mm = kTickMm;
  double area = 0.0, perimeter = 0.0;
  for (const slicer::Contour& c : section) {
    area += c.area_mm2;
    perimeter += slicer::Perimeter(c.points, c.closed);
  }
  int64_t tick = 0;
  for (size_t b = 0; b < bands.size(); ++b) {
    slicer::Region r;
    r.id = static_cast<uint32_t>(b);
    r.slab = static_cast<uint32_t>(b);
    r.alpha = bands[b].layers;
    r.thickness_mm = bands[b].thickness.mm();
    r.z_lo_mm = z0_mm + tick * kTickMm;
    const int64_t ticks = std::llround(r.thickness_mm / kTickMm);
    for (int i = 1; i <= bands[b].layers; ++i) {
      tick += ticks;
      slicer::Layer l;
      l.index = i;
      l.tick = tick;
      l.z_top_mm = z0_mm + tick * kTickMm;
      l.thickness_mm = r.thickness_mm;
      l.contours = section;
      l.area_mm2 = area;
      l.perimeter_mm = perimeter;
      plan.steps.push_back({tick, l.z_top_mm, {{r.id, static_cast<uint32_t>(i - 1)}}});
      r.layers.push_back(std::move(l));
    }
    r.z_hi_mm = z0_mm + tick * kTickMm;
    plan.summary.layers += r.layers.size();
    plan.summary.area_passes_mm2 += area * r.layers.size();
    plan.summary.perimeter_mm += perimeter * r.layers.size();
    plan.regions.push_back(std::move(r));
  }
  plan.summary.machine_steps = plan.steps.size();
  return plan;
}

}  // namespace fdm::pipeline
