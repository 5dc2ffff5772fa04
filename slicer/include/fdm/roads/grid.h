// The machine grid: every road point is a whole number of micrometres, the unit of the machine
// program (hwlink's commands). Contours are snapped to this grid before any offset is taken, so
// two regions that share contour geometry (neighbours at one z, or one region across a thickness
// change) are offset from the same integer points and give the same boundary roads.
//
// Thread-safety: value types and pure functions.
#pragma once

#include <cmath>
#include <cstdint>

namespace fdm::roads {

inline constexpr double kGridMm = 0.001;  // one micrometre
inline constexpr double kGridPerMm = 1000.0;

// A point on the machine grid, in micrometres.
struct GridPoint {
  int64_t x = 0;
  int64_t y = 0;
  friend constexpr bool operator==(const GridPoint&, const GridPoint&) = default;
};

// Millimetres to the nearest grid step (halves away from zero).
inline int64_t ToGrid(double mm) { return std::llround(mm * kGridPerMm); }
inline double FromGrid(int64_t um) { return static_cast<double>(um) * kGridMm; }

// The distance between two grid points, in millimetres.
inline double DistanceMm(GridPoint a, GridPoint b) {
  return std::hypot(static_cast<double>(a.x - b.x), static_cast<double>(a.y - b.y)) * kGridMm;
}

}  // namespace fdm::roads
