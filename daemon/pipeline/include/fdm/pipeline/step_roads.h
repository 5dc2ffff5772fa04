// The roads of a plan as they are laid: per machine z step, one group per layer thickness laid
// there (thinnest first), each with its region layers and its roads in laying order.
//
// Thread-safety: value types.
#pragma once

#include <cstdint>
#include <vector>

#include "fdm/roads/road.h"
#include "fdm/roads/road_order.h"
#include "fdm/slicer/build_plan.h"

namespace fdm::pipeline {

struct RoadGroup {
  double thickness_mm = 0.0;
  std::vector<slicer::LayerRef> layers;  // the region layers laid in this group
  std::vector<double> sliver_area_mm2;   // per layer: what no calibrated road reaches
  roads::OrderedRoads ordered;
};

struct StepRoads {
  double z_mm = 0.0;
  std::vector<RoadGroup> groups;
};

// A sliver with where it is: the z of its layer and the region.
struct PlacedSliver {
  double z_mm = 0.0;
  uint32_t region = 0;
  roads::Sliver sliver;
};

}  // namespace fdm::pipeline
