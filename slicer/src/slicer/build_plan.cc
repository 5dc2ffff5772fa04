#include "fdm/slicer/build_plan.h"

#include "fdm/slicer/contour_union.h"
#include "fdm/slicer/height_grid.h"
#include "fdm/slicer/split_layers.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>

namespace fdm::slicer {
namespace {

constexpr double kHorizontal = 1.0 - 1e-6;

// The thickest layer (in ticks) each sub-slab may use under `method`, indexed [slab][sub_slab]:
// the thickness of its slope-driven alpha (local), the thinnest such in its slab
// (conventional), or the uniform thickness.
std::vector<std::vector<int64_t>> ChooseThickest(const SlabDecomposition& d, SlicingMethod method) {
  std::vector<std::vector<int64_t>> thickest(d.slabs.size());
  const int64_t tps = d.grid.ticks_per_slab;
  for (size_t s = 0; s < d.slabs.size(); ++s) {
    const Slab& slab = d.slabs[s];
    int slab_alpha = 1;
    for (const SubSlab& sub : slab.sub_slabs) slab_alpha = std::max(slab_alpha, sub.alpha);
    for (const SubSlab& sub : slab.sub_slabs) {
      switch (method) {
        case SlicingMethod::kUniform:
          thickest[s].push_back(d.grid.Ticks(d.params.uniform_thickness));
          break;
        case SlicingMethod::kConventional:
          thickest[s].push_back(tps / slab_alpha);
          break;
        case SlicingMethod::kLocal:
        case SlicingMethod::kLocalSplit:
          thickest[s].push_back(tps / sub.alpha);
          break;
      }
    }
  }
  return thickest;
}

// The thicknesses (in ticks) a region may stack: the calibrated ones up to `thickest`, or only
// the uniform one.
std::vector<int64_t> AllowedThicknesses(const SlabDecomposition& d, SlicingMethod method,
                                        int64_t thickest) {
  if (method == SlicingMethod::kUniform) return {thickest};
  std::vector<int64_t> allowed;
  for (Length t : d.params.thicknesses) {
    const int64_t ticks = d.grid.Ticks(t);
    if (ticks <= thickest) allowed.push_back(ticks);
  }
  if (allowed.empty()) allowed.push_back(thickest);
  return allowed;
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

// The section of a layer: at its mid-height, kept inside the slab (a stack that overshoots its
// slab by a fraction of a layer is sectioned within the slab).
double SectionHeight(double bottom_mm, double top_mm, const Slab& slab) {
  return 0.5 * (std::max(bottom_mm, slab.z_lo_mm) + std::min(top_mm, slab.z_hi_mm));
}

// A region whose material lies wholly between two section heights (a feature thinner than
// half its layer) would lose every layer; give it the one layer of its stack whose span holds
// the middle of its material, sectioned there (and united, as every layer of a region of
// overlapping shells is).
void AddThinFeatureLayer(PlaneSlicer& slicer, const SubSlab& sub, const Slab& slab,
                         const std::vector<int64_t>& stack, const BuildPlan& plan, bool unite,
                         Region& r) {
  double lo = slab.z_hi_mm, hi = slab.z_lo_mm;
  for (uint32_t f : sub.facets) {
    lo = std::min(lo, std::max(slicer.z_min(f), slab.z_lo_mm));
    hi = std::max(hi, std::min(slicer.z_max(f), slab.z_hi_mm));
  }
  if (!(hi > lo) || stack.empty()) return;
  const double z_mid = 0.5 * (lo + hi);
  std::vector<Contour> contours = slicer.Slice(z_mid, SectionSide::kFromBelow, sub.facets);
  if (contours.empty()) return;
  if (unite) contours = UniteContours(contours);
  int64_t tick = slab.tick_lo;
  size_t k = 0;
  for (; k < stack.size(); ++k) {
    tick += stack[k];
    if (plan.z0_mm + static_cast<double>(tick) * plan.tick_mm >= z_mid || k + 1 == stack.size()) {
      break;
    }
  }
  Layer layer;
  layer.index = static_cast<int>(k) + 1;
  layer.tick = tick;
  layer.z_top_mm = plan.z0_mm + static_cast<double>(layer.tick) * plan.tick_mm;
  layer.thickness_mm = static_cast<double>(stack[k]) * plan.tick_mm;
  layer.contours = std::move(contours);
  MeasureLayer(layer);
  r.layers.push_back(std::move(layer));
}

// True when the sub-slab's surface belongs to more than one solid shell (overlapping shells of
// one part, joined into one sub-slab): its sections overlap and must be united.
bool SeveralSolidShells(const mesh::PreparedMesh& part, const SubSlab& sub) {
  uint32_t first = mesh::kNoShell;
  for (uint32_t f : sub.facets) {
    const uint32_t shell = part.shells.facet_shell[f];
    if (shell == mesh::kNoShell || part.shells.shells[shell].is_void()) continue;
    if (first == mesh::kNoShell) {
      first = shell;
    } else if (shell != first) {
      return true;
    }
  }
  return false;
}

void SummarizeParts(const mesh::PreparedMesh& part, const std::vector<uint32_t>& shell_part,
                    BuildPlan& plan) {
  auto& parts = plan.summary.parts;
  auto at = [&](uint32_t p) -> PartSummary& {
    if (p >= parts.size()) {
      const size_t old = parts.size();
      parts.resize(p + 1);
      for (size_t i = old; i < parts.size(); ++i) {
        parts[i].part = static_cast<uint32_t>(i);
        parts[i].mesh_z_min_mm = INFINITY;
        parts[i].mesh_z_max_mm = -INFINITY;
      }
    }
    return parts[p];
  };
  for (uint32_t s = 0; s < part.shells.shells.size(); ++s) {
    const mesh::Shell& shell = part.shells.shells[s];
    PartSummary& ps = at(s < shell_part.size() ? shell_part[s] : 0);
    if (shell.closed) ps.mesh_volume_mm3 += shell.volume_mm3;
    ps.mesh_z_min_mm = std::min(ps.mesh_z_min_mm, shell.bounds.min.z);
    ps.mesh_z_max_mm = std::max(ps.mesh_z_max_mm, shell.bounds.max.z);
  }
  for (const Region& r : plan.regions) {
    PartSummary& ps = at(r.part);
    for (const Layer& l : r.layers) {
      ps.deposited_volume_mm3 += l.area_mm2 * l.thickness_mm;
      ps.built_top_mm = std::max(ps.built_top_mm, l.z_top_mm);
    }
  }
}

}  // namespace

Result<BuildPlan> PlanLayers(const mesh::PreparedMesh& part, const SlabDecomposition& d,
                             SlicingMethod method, const std::vector<uint32_t>& shell_part) {
  FDM_RETURN_IF_ERROR(Validate(d.params));
  BuildPlan plan;
  plan.method = method;
  plan.params = d.params;
  plan.z0_mm = d.z0_mm;
  const auto thickest = ChooseThickest(d, method);
  plan.tick_mm = d.grid.tick_mm;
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
      // The stack aims at the drawn height of a key height the grid rounded.
      const double span = (slab.z_hi_target_mm - slab.z_lo_mm) / plan.tick_mm;
      const std::vector<int64_t> stack =
          FillSpan(span, AllowedThicknesses(d, method, thickest[s][k]));
      r.alpha = static_cast<int>(stack.size());
      r.thickness_mm = static_cast<double>(stack.empty() ? 0 : stack.front()) * plan.tick_mm;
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
      const bool unite = SeveralSolidShells(part, sub);
      int64_t tick = slab.tick_lo;
      for (size_t i = 0; i < stack.size(); ++i) {
        const double bottom = d.z0_mm + static_cast<double>(tick) * plan.tick_mm;
        tick += stack[i];
        const double top = d.z0_mm + static_cast<double>(tick) * plan.tick_mm;
        std::vector<Contour> contours =
            slicer.Slice(SectionHeight(bottom, top, slab), SectionSide::kFromBelow, sub.facets);
        if (contours.empty()) continue;
        if (unite) contours = UniteContours(contours);
        Layer layer;
        layer.index = static_cast<int>(i) + 1;
        layer.tick = tick;
        layer.z_top_mm = top;
        layer.thickness_mm = static_cast<double>(stack[i]) * plan.tick_mm;
        layer.contours = std::move(contours);
        MeasureLayer(layer);
        r.layers.push_back(std::move(layer));
      }
      if (r.layers.empty()) AddThinFeatureLayer(slicer, sub, slab, stack, plan, unite, r);
      if (method == SlicingMethod::kLocalSplit) {
        SplitRegionInterior(r, slab.tick_lo, d.params, plan.z0_mm, plan.tick_mm);
      }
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
  SummarizeParts(part, shell_part, plan);
  return plan;
}

}  // namespace fdm::slicer
