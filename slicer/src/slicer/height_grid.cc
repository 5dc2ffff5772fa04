#include "fdm/slicer/height_grid.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

namespace fdm::slicer {
namespace {

constexpr int64_t kMaxTicksPerSlab = 100'000;

}  // namespace

Result<HeightGrid> HeightGrid::For(const SlicingParameters& params, double z0_mm) {
  int64_t lcm = 1;
  auto add = [&](Length t) { lcm = std::lcm(lcm, int64_t{LayersPerSlab(params, t)}); };
  for (Length t : params.thicknesses) {
    add(t);
    if (lcm > kMaxTicksPerSlab) break;
  }
  add(params.uniform_thickness);
  add(params.l_min);
  if (lcm > kMaxTicksPerSlab) {
    return Status::InvalidArgument(
        "the calibrated thicknesses give too fine a grid of heights: their layer counts per "
        "slab have a least common multiple over " +
        std::to_string(kMaxTicksPerSlab));
  }
  HeightGrid grid;
  grid.z0_mm = z0_mm;
  grid.ticks_per_slab = lcm;
  grid.tick_mm = params.l_max.mm() / static_cast<double>(lcm);
  return grid;
}

int64_t HeightGrid::Ticks(Length thickness) const {
  return std::max<int64_t>(1, std::llround(thickness.mm() / tick_mm));
}

int64_t HeightGrid::TickAt(double z_mm) const { return std::llround((z_mm - z0_mm) / tick_mm); }

std::vector<int64_t> FillSpan(double span, std::span<const int64_t> allowed) {
  if (!(span > 0) || allowed.empty()) return {};
  std::vector<int64_t> sizes(allowed.begin(), allowed.end());
  std::sort(sizes.begin(), sizes.end());
  sizes.erase(std::unique(sizes.begin(), sizes.end()), sizes.end());
  // Fewest layers that reach each sum up to the span plus one thinnest layer (the nearest
  // sum above the span is never further up than that).
  const int64_t limit = static_cast<int64_t>(std::ceil(span)) + sizes.front();
  constexpr int kNone = std::numeric_limits<int>::max();
  std::vector<int> count(static_cast<size_t>(limit) + 1, kNone);
  std::vector<int64_t> last(static_cast<size_t>(limit) + 1, 0);
  count[0] = 0;
  for (int64_t s = 1; s <= limit; ++s) {
    // Thickest first, so among stacks of equal count the one with thicker layers is kept.
    for (auto t = sizes.rbegin(); t != sizes.rend(); ++t) {
      if (*t > s || count[static_cast<size_t>(s - *t)] == kNone) continue;
      const int c = count[static_cast<size_t>(s - *t)] + 1;
      if (c < count[static_cast<size_t>(s)]) {
        count[static_cast<size_t>(s)] = c;
        last[static_cast<size_t>(s)] = *t;
      }
    }
  }
  constexpr double kExact = 1e-6;  // ticks
  int64_t best = -1;
  double best_error = 0.0;
  for (int64_t s = 1; s <= limit; ++s) {
    if (count[static_cast<size_t>(s)] == kNone) continue;
    double e = std::abs(static_cast<double>(s) - span);
    if (e < kExact) e = 0.0;
    if (best < 0 || e < best_error - kExact ||
        (e <= best_error + kExact &&
         count[static_cast<size_t>(s)] < count[static_cast<size_t>(best)])) {
      best = s;
      best_error = e;
    }
  }
  std::vector<int64_t> layers;
  for (int64_t s = best; s > 0; s -= last[static_cast<size_t>(s)]) {
    layers.push_back(last[static_cast<size_t>(s)]);
  }
  std::sort(layers.rbegin(), layers.rend());
  return layers;
}

}  // namespace fdm::slicer
