// The order roads are laid in: short travel between them, seams where the layer put them.
//
// The layers of one group (laid one after another at one z step and thickness) are ordered
// together: islands by greedy nearest neighbour from the head's position, improved by 2-opt; in
// each island the perimeters first, outside in, each starting at its seam (layer_roads.h), then
// fill and gap fill by nearest neighbour (an open road may be laid either way, a fill loop starts
// at its vertex nearest the head), improved by 2-opt within a window of 40 roads. The naive order
// (islands and roads as made, loops from their first point, lines as made) is measured too, so
// the report can say what ordering saved.
//
// Thread-safety: pure.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "fdm/roads/road.h"

namespace fdm::roads {

struct LaidRoad {
  uint32_t layer = 0;   // index into the group's layers
  uint32_t island = 0;  // index into that layer's islands
  Road road;            // as laid: loops rotated, open roads possibly reversed
};

struct OrderedRoads {
  std::vector<LaidRoad> roads;
  GridPoint end;                 // where the head is after the last road
  double travel_mm = 0.0;        // from `start`, between roads, in this order
  double naive_travel_mm = 0.0;  // the same in the order the roads were made
};

OrderedRoads OrderRoads(std::span<const LayerRoads* const> layers, GridPoint start);

}  // namespace fdm::roads
