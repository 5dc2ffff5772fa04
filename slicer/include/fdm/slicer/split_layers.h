// Thin skin, thick core (Sabourin et al. 1996-97, on top of local adaptive slicing): each
// region's section is split into an exterior band, laid at the region's own thickness so the
// cusp of local adaptive slicing is kept, and an interior, laid in the thickest calibrated layers
// that stack where every thin layer they span has interior (docs/METHOD.md, section 9).
//
// For a run of k thin layers of thickness t that fill one layer of a thicker calibrated
// thickness T = k t (the thickest that divides the slab from its lower plane and whose thin
// layers all hold material), the thick interior is the intersection of the k sections, each
// offset inward by SlicingParameters::split_band (Clipper, round joins, on the nanometre grid of
// contour_union.h), opened by a quarter of the band so that no piece narrower than half the band
// is laid thick. It is laid once, at the top of the last of the k thin layers, with the flow of
// T; each of the k thin layers keeps its section minus that interior (the band; what is interior
// in some of the k layers but not in all of them stays with the band). Band and interior are one
// Clipper difference apart, so they share their boundary: disjoint, and together the section.
//
// Thread-safety: pure functions.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "fdm/slicer/build_plan.h"

namespace fdm::slicer {

// The section `contours` offset inward by `band` (outers shrink, holes grow).
std::vector<Contour> InsetContours(std::span<const Contour> contours, Length band);

// Splits the layers of `region` (laid by local slicing, every layer kWhole, sorted by top) into
// bands and thick interiors as the file comment says. `tick_lo` is its slab's lower plane, `z0_mm`
// and `tick_mm` the plan's height grid. A region without a run that stacks is left as it is.
void SplitRegionInterior(Region& region, int64_t tick_lo, const SlicingParameters& params,
                         double z0_mm, double tick_mm);

// The thick interior layer of `region` whose span holds the thin layer `layer`, or null.
const Layer* InteriorOver(const Region& region, const Layer& layer);

// How a split region's layers measure against the same region's whole sections, summed over its
// thin layers (Clipper, nanometre grid):
struct SplitCheck {
  uint32_t thin_layers = 0;
  uint32_t interior_layers = 0;
  double whole_mm2 = 0.0;              // the whole sections
  double overlap_mm2 = 0.0;            // band and interior both
  double uncovered_mm2 = 0.0;          // the section where neither band nor interior is
  double interior_over_air_mm2 = 0.0;  // interior outside the section of a thin layer it spans
  double band_outside_mm2 = 0.0;       // band outside its section
};

// REQUIRES: `whole` is the region `split` was made from (the same layers before the split).
// A thin layer of `split` with no layer of the same top in `whole` counts wholly as outside.
SplitCheck CheckRegionSplit(const Region& split, const Region& whole);

}  // namespace fdm::slicer
