// HeightGrid: the integer grid every slab plane and layer top of a build lies on, and the rule
// that fills a span between two planes with calibrated layers (docs/METHOD.md, section 8).
//
// One tick is L_max / lcm(n_t), where n_t = L_max / t for every calibrated thickness t and the
// uniform one: every calibrated thickness is a whole number of ticks, so any stack of them is
// too, and tops of different regions that meet are exactly equal. A height reachable by stacking
// calibrated thicknesses is a multiple of the tick (their greatest common divisor), so rounding a
// drawn height to the grid is exact where calibrated layers can reach it and off by at most half
// a tick (at most half the thinnest thickness) where they cannot.
//
// Thread-safety: values and pure functions.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "fdm/common/result.h"
#include "fdm/slicer/slicing_parameters.h"

namespace fdm::slicer {

struct HeightGrid {
  double z0_mm = 0.0;          // tick 0: the build's lowest point
  double tick_mm = 0.0;        // the height of one tick
  int64_t ticks_per_slab = 1;  // L_max in ticks

  // The grid of `params` from `z0_mm`. InvalidArgument when the thicknesses' least common
  // multiple of layers per slab is too large to keep exact integer heights (over 100,000).
  static Result<HeightGrid> For(const SlicingParameters& params, double z0_mm);

  int64_t Ticks(Length thickness) const;  // a thickness in ticks (rounded)
  int64_t TickAt(double z_mm) const;      // the nearest tick to a height
  double Z(int64_t tick) const { return z0_mm + static_cast<double>(tick) * tick_mm; }
};

// The layers (each a thickness in ticks, bottom first) that fill a span of `span` ticks (a
// fraction where the span ends at a drawn height off the grid) from `allowed` (thicknesses in
// ticks, any order, none zero). The rule: a stack that sums to the span exactly (within a
// millionth of a tick), with as few layers as possible; where none does, the stack whose sum is
// nearest the span (then the fewer layers). At least one layer is laid whenever `span` > 0, so a
// feature is never lost. Thicker layers go first.
// REQUIRES: !allowed.empty(), span <= 100 * max(allowed).
std::vector<int64_t> FillSpan(double span, std::span<const int64_t> allowed);

}  // namespace fdm::slicer
