#include "fdm/roads/road.h"

namespace fdm::roads {

std::string_view RoadKindName(RoadKind kind) {
  switch (kind) {
    case RoadKind::kPerimeter:
      return "perimeter";
    case RoadKind::kFill:
      return "fill";
    case RoadKind::kGapFill:
      return "gap fill";
  }
  return "road";
}

double Road::LengthMm() const {
  double l = 0.0;
  for (size_t i = 1; i < points.size(); ++i) l += DistanceMm(points[i - 1], points[i]);
  return l;
}

}  // namespace fdm::roads
