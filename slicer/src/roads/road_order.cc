#include "fdm/roads/road_order.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace fdm::roads {
namespace {

constexpr size_t kTwoOptWindow = 40;
constexpr int kTwoOptPasses = 4;

double D(GridPoint a, GridPoint b) {
  return std::hypot(static_cast<double>(a.x - b.x), static_cast<double>(a.y - b.y));
}

GridPoint Start(const Road& r) { return r.points.front(); }
GridPoint End(const Road& r) { return r.points.back(); }

void Reverse(Road& r) { std::reverse(r.points.begin(), r.points.end()); }

// Rotates a loop to start at its vertex nearest `p`.
void StartLoopNear(Road& r, GridPoint p) {
  if (r.points.size() < 3) return;
  size_t best = 0;
  double best_d = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i + 1 < r.points.size(); ++i) {
    const double d = D(r.points[i], p);
    if (d < best_d) {
      best_d = d;
      best = i;
    }
  }
  if (best == 0) return;
  std::vector<GridPoint> ring(r.points.begin(), r.points.end() - 1);
  std::rotate(ring.begin(), ring.begin() + static_cast<std::ptrdiff_t>(best), ring.end());
  ring.push_back(ring.front());
  r.points = std::move(ring);
}

// 2-opt on a path of items from `from`, each entered at start(i) and left at end(i); reversing a
// run reverses every item in it. Moves within `kTwoOptWindow`.
template <typename Item, typename StartFn, typename EndFn, typename FlipFn>
void TwoOpt(std::vector<Item>& items, GridPoint from, StartFn start, EndFn end, FlipFn flip) {
  const size_t n = items.size();
  if (n < 3) return;
  auto exit_of = [&](size_t i) { return i == 0 ? from : end(items[i - 1]); };
  for (int pass = 0; pass < kTwoOptPasses; ++pass) {
    bool improved = false;
    for (size_t i = 0; i + 1 < n; ++i) {
      for (size_t j = i + 1; j < n && j <= i + kTwoOptWindow; ++j) {
        const GridPoint a = exit_of(i);
        const double before =
            D(a, start(items[i])) + (j + 1 < n ? D(end(items[j]), start(items[j + 1])) : 0.0);
        const double after =
            D(a, end(items[j])) + (j + 1 < n ? D(start(items[i]), start(items[j + 1])) : 0.0);
        if (after + 1e-6 < before) {
          std::reverse(items.begin() + static_cast<std::ptrdiff_t>(i),
                       items.begin() + static_cast<std::ptrdiff_t>(j) + 1);
          for (size_t k = i; k <= j; ++k) flip(items[k]);
          improved = true;
        }
      }
    }
    if (!improved) break;
  }
}

struct IslandRef {
  uint32_t layer = 0;
  uint32_t island = 0;
  GridPoint entry;
};

// Orders the fill and gap roads of an island from `pos`: nearest neighbour, then 2-opt.
std::vector<Road> OrderFill(std::vector<Road> roads, GridPoint pos) {
  std::vector<Road> out;
  out.reserve(roads.size());
  std::vector<bool> used(roads.size(), false);
  for (size_t step = 0; step < roads.size(); ++step) {
    size_t best = 0;
    bool flip = false;
    double best_d = std::numeric_limits<double>::infinity();
    for (size_t i = 0; i < roads.size(); ++i) {
      if (used[i]) continue;
      const Road& r = roads[i];
      double d = D(pos, Start(r));
      bool f = false;
      if (r.closed) {
        for (const GridPoint& p : r.points) d = std::min(d, D(pos, p));
      } else if (const double e = D(pos, End(r)); e < d) {
        d = e;
        f = true;
      }
      if (d < best_d) {
        best_d = d;
        best = i;
        flip = f;
      }
    }
    used[best] = true;
    Road r = std::move(roads[best]);
    if (r.closed) {
      StartLoopNear(r, pos);
    } else if (flip) {
      Reverse(r);
    }
    pos = End(r);
    out.push_back(std::move(r));
  }
  return out;
}

}  // namespace

OrderedRoads OrderRoads(std::span<const LayerRoads* const> layers, GridPoint start) {
  OrderedRoads result;
  // The naive order.
  GridPoint pos = start;
  std::vector<IslandRef> islands;
  for (uint32_t l = 0; l < layers.size(); ++l) {
    for (uint32_t i = 0; i < layers[l]->islands.size(); ++i) {
      const Island& island = layers[l]->islands[i];
      if (island.roads.empty()) continue;
      islands.push_back({l, i, Start(island.roads.front())});
      for (const Road& r : island.roads) {
        result.naive_travel_mm += D(pos, Start(r)) * kGridMm;
        pos = End(r);
      }
    }
  }
  // Islands: nearest neighbour on their entry points, then 2-opt.
  std::vector<IslandRef> order;
  order.reserve(islands.size());
  pos = start;
  std::vector<bool> used(islands.size(), false);
  for (size_t step = 0; step < islands.size(); ++step) {
    size_t best = 0;
    double best_d = std::numeric_limits<double>::infinity();
    for (size_t i = 0; i < islands.size(); ++i) {
      if (!used[i] && D(pos, islands[i].entry) < best_d) {
        best_d = D(pos, islands[i].entry);
        best = i;
      }
    }
    used[best] = true;
    order.push_back(islands[best]);
    pos = islands[best].entry;
  }
  TwoOpt(
      order, start, [](const IslandRef& r) { return r.entry; },
      [](const IslandRef& r) { return r.entry; }, [](IslandRef&) {});

  pos = start;
  for (const IslandRef& ref : order) {
    const Island& island = layers[ref.layer]->islands[ref.island];
    std::vector<Road> fill;
    for (const Road& r : island.roads) {
      if (r.kind == RoadKind::kPerimeter) {
        result.travel_mm += D(pos, Start(r)) * kGridMm;
        pos = End(r);
        result.roads.push_back({ref.layer, ref.island, r});
      } else {
        fill.push_back(r);
      }
    }
    std::vector<Road> ordered = OrderFill(std::move(fill), pos);
    TwoOpt(ordered, pos, Start, End, Reverse);
    for (Road& r : ordered) {
      result.travel_mm += D(pos, Start(r)) * kGridMm;
      pos = End(r);
      result.roads.push_back({ref.layer, ref.island, std::move(r)});
    }
  }
  result.end = pos;
  return result;
}

}  // namespace fdm::roads
