#include "fdm/slicer/build_plan.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>

namespace fdm::slicer {
namespace {

constexpr double kHorizontal = 1.0 - 1e-6;

// The alpha each sub-slab gets under `method`, indexed [slab][sub_slab].
std::vector<std::vector<int>> ChooseAlphas(const SlabDecomposition& d, SlicingMethod method) {
  std::vector<std::vector<int>> alphas(d.slabs.size());
  const int uniform = LayersPerSlab(d.params, d.params.uniform_thickness);
  for (size_t s = 0; s < d.slabs.size(); ++s) {
    const Slab& slab = d.slabs[s];
    int slab_alpha = 1;
    for (const SubSlab& sub : slab.sub_slabs) slab_alpha = std::max(slab_alpha, sub.alpha);
    for (const SubSlab& sub : slab.sub_slabs) {
      switch (method) {
        case SlicingMethod::kUniform:
          alphas[s].push_back(uniform);
          break;
        case SlicingMethod::kConventional:
          alphas[s].push_back(slab_alpha);
          break;
        case SlicingMethod::kLocal:
          alphas[s].push_back(sub.alpha);
          break;
      }
    }
  }
  return alphas;
}

int64_t TicksPerSlab(const std::vector<std::vector<int>>& alphas) {
  int64_t lcm = 1;
  for (const auto& slab : alphas) {
    for (int a : slab) lcm = std::lcm(lcm, int64_t{a});
  }
  return lcm;
}

// For every sub-slab of the slab, the distinct tests that joined its contour pairs, in one pass
// over the pairs.
std::vector<std::vector<MatchTest>> FormingTests(const Slab& slab) {
  std::vector<uint32_t> lower_sub(slab.lower.size()), upper_sub(slab.upper.size());
  for (uint32_t k = 0; k < slab.sub_slabs.size(); ++k) {
    for (uint32_t i : slab.sub_slabs[k].lower_contours) lower_sub[i] = k;
    for (uint32_t j : slab.sub_slabs[k].upper_contours) upper_sub[j] = k;
  }
  std::vector<uint32_t> masks(slab.sub_slabs.size(), 0);
  for (const ContourPair& p : slab.pairs) {
    if (p.outcome == MatchOutcome::kImpossible) continue;
    if (lower_sub[p.lower] != upper_sub[p.upper]) continue;
    masks[lower_sub[p.lower]] |= 1u << static_cast<int>(p.decided_by);
  }
  std::vector<std::vector<MatchTest>> tests(slab.sub_slabs.size());
  for (size_t k = 0; k < masks.size(); ++k) {
    for (int t = 0; t <= static_cast<int>(MatchTest::kVirtual); ++t) {
      if (masks[k] & (1u << t)) tests[k].push_back(static_cast<MatchTest>(t));
    }
  }
  return tests;
}

void MeasureLayer(Layer& layer) {
  for (const Contour& c : layer.contours) {
    layer.area_mm2 += c.area_mm2;
    layer.perimeter_mm += Perimeter(c.points, c.closed);
  }
}

// A region whose material lies wholly between two section heights (a feature thinner than
// half its layer) would lose every layer; give it the one layer whose span holds the middle of
// its material, sectioned there.
void AddThinFeatureLayer(PlaneSlicer& slicer, const SubSlab& sub, const Slab& slab, uint32_t s,
                         int64_t ticks_per_slab, const BuildPlan& plan, Region& r) {
  double lo = slab.z_hi_mm, hi = slab.z_lo_mm;
  for (uint32_t f : sub.facets) {
    lo = std::min(lo, std::max(slicer.z_min(f), slab.z_lo_mm));
    hi = std::max(hi, std::min(slicer.z_max(f), slab.z_hi_mm));
  }
  if (!(hi > lo)) return;
  const double z_mid = 0.5 * (lo + hi);
  std::vector<Contour> contours = slicer.Slice(z_mid, SectionSide::kFromBelow, sub.facets);
  if (contours.empty()) return;
  const int k =
      std::clamp(static_cast<int>((z_mid - slab.z_lo_mm) / r.thickness_mm) + 1, 1, r.alpha);
  Layer layer;
  layer.index = k;
  layer.tick = int64_t{s} * ticks_per_slab + k * (ticks_per_slab / r.alpha);
  layer.z_top_mm = plan.z0_mm + static_cast<double>(layer.tick) * plan.tick_mm;
  layer.thickness_mm = r.thickness_mm;
  layer.contours = std::move(contours);
  MeasureLayer(layer);
  r.layers.push_back(std::move(layer));
}

}  // namespace

Result<BuildPlan> PlanLayers(const mesh::PreparedMesh& part, const SlabDecomposition& d,
                             SlicingMethod method, const std::vector<uint32_t>& shell_part) {
  FDM_RETURN_IF_ERROR(Validate(d.params));
  BuildPlan plan;
  plan.method = method;
  plan.params = d.params;
  plan.z0_mm = d.z0_mm;
  const auto alphas = ChooseAlphas(d, method);
  const int64_t ticks_per_slab = TicksPerSlab(alphas);
  if (ticks_per_slab > (int64_t{1} << 40) / static_cast<int64_t>(d.slabs.size() + 1)) {
    return Status::InvalidArgument(
        "the calibrated thicknesses give too fine a grid of heights: their layer counts per "
        "slab have a least common multiple of " +
        std::to_string(ticks_per_slab));
  }
  const double l_max = d.params.l_max.mm();
  plan.tick_mm = l_max / static_cast<double>(ticks_per_slab);
  const double reachable_nz = d.params.c_max / d.params.l_min;

  PlaneSlicer slicer(part);
  for (uint32_t s = 0; s < d.slabs.size(); ++s) {
    const Slab& slab = d.slabs[s];
    std::vector<std::vector<MatchTest>> forming = FormingTests(slab);
    for (uint32_t k = 0; k < slab.sub_slabs.size(); ++k) {
      const SubSlab& sub = slab.sub_slabs[k];
      Region r;
      r.id = static_cast<uint32_t>(plan.regions.size());
      r.slab = s;
      r.sub_slab = k;
      r.part = (sub.shell < shell_part.size()) ? shell_part[sub.shell] : 0;
      r.z_lo_mm = slab.z_lo_mm;
      r.z_hi_mm = slab.z_hi_mm;
      r.alpha = alphas[s][k];
      r.thickness_mm = l_max / r.alpha;
      r.max_abs_nz = sub.max_abs_nz;
      r.kind = sub.kind;
      r.direction = sub.direction;
      r.probable = sub.probable;
      r.formed_by = std::move(forming[k]);
      for (uint32_t f : sub.facets) {
        const double nz = slicer.abs_nz(f);
        if (nz >= kHorizontal) continue;  // a horizontal face has no stair step
        const double cusp = r.thickness_mm * nz;
        r.worst_cusp_mm = std::max(r.worst_cusp_mm, cusp);
        if (nz <= reachable_nz)
          r.worst_cusp_reachable_mm = std::max(r.worst_cusp_reachable_mm, cusp);
      }
      const int64_t ticks_per_layer = ticks_per_slab / r.alpha;
      for (int i = 1; i <= r.alpha; ++i) {
        const double z_section = slab.z_lo_mm + (i - 0.5) * r.thickness_mm;
        std::vector<Contour> contours =
            slicer.Slice(z_section, SectionSide::kFromBelow, sub.facets);
        if (contours.empty()) continue;
        Layer layer;
        layer.index = i;
        layer.tick = int64_t{s} * ticks_per_slab + i * ticks_per_layer;
        layer.z_top_mm = d.z0_mm + static_cast<double>(layer.tick) * plan.tick_mm;
        layer.thickness_mm = r.thickness_mm;
        layer.contours = std::move(contours);
        MeasureLayer(layer);
        r.layers.push_back(std::move(layer));
      }
      if (r.layers.empty()) AddThinFeatureLayer(slicer, sub, slab, s, ticks_per_slab, plan, r);
      plan.regions.push_back(std::move(r));
    }
  }

  std::map<int64_t, MachineStep> steps;
  for (const Region& r : plan.regions) {
    for (uint32_t i = 0; i < r.layers.size(); ++i) {
      MachineStep& step = steps[r.layers[i].tick];
      step.tick = r.layers[i].tick;
      step.z_mm = r.layers[i].z_top_mm;
      step.layers.push_back({r.id, i});
    }
  }
  for (auto& [tick, step] : steps) plan.steps.push_back(std::move(step));

  PlanSummary& sum = plan.summary;
  sum.machine_steps = plan.steps.size();
  for (const Region& r : plan.regions) {
    sum.layers += r.layers.size();
    for (const Layer& l : r.layers) {
      sum.area_passes_mm2 += l.area_mm2;
      sum.perimeter_mm += l.perimeter_mm;
    }
    sum.worst_cusp_mm = std::max(sum.worst_cusp_mm, r.worst_cusp_mm);
    sum.worst_cusp_reachable_mm = std::max(sum.worst_cusp_reachable_mm, r.worst_cusp_reachable_mm);
  }
  return plan;
}

}  // namespace fdm::slicer
