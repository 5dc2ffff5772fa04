// Plane geometry for contours: Point2, Box2 and polygon measures, in millimetres. A polygon is a
// closed ring of points (the first point is not repeated); counter-clockwise rings have positive
// area.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <span>

namespace fdm::slicer {

struct Point2 {
  double x = 0.0;
  double y = 0.0;
  friend constexpr bool operator==(const Point2&, const Point2&) = default;
};

// An axis-aligned rectangle; empty until a point is added.
struct Box2 {
  Point2 min{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  Point2 max{-std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};

  bool empty() const { return min.x > max.x; }
  void Add(Point2 p) {
    min = {std::min(min.x, p.x), std::min(min.y, p.y)};
    max = {std::max(max.x, p.x), std::max(max.y, p.y)};
  }
  void Add(const Box2& b) {
    if (b.empty()) return;
    Add(b.min);
    Add(b.max);
  }
  bool Contains(const Box2& b) const {
    return !b.empty() && b.min.x >= min.x && b.min.y >= min.y && b.max.x <= max.x &&
           b.max.y <= max.y;
  }
  // True when the interiors of the two boxes share area (boxes that only touch do not).
  bool Overlaps(const Box2& b) const {
    return !empty() && !b.empty() && min.x < b.max.x && b.min.x < max.x && min.y < b.max.y &&
           b.min.y < max.y;
  }
  // The gap between two boxes (0 when they overlap or touch).
  double DistanceTo(const Box2& b) const {
    double dx = std::max({0.0, b.min.x - max.x, min.x - b.max.x});
    double dy = std::max({0.0, b.min.y - max.y, min.y - b.max.y});
    return std::hypot(dx, dy);
  }
};

// The signed area of the closed ring (shoelace formula): positive when counter-clockwise.
double SignedArea(std::span<const Point2> ring);

// Length of the closed ring (or of the open polyline when `closed` is false).
double Perimeter(std::span<const Point2> ring, bool closed = true);

Box2 BoundsOf(std::span<const Point2> ring);

// True when `p` is inside the closed ring (even-odd rule; points on the boundary may go either
// way).
bool PointInRing(Point2 p, std::span<const Point2> ring);

// True when no two non-adjacent edges of the closed ring intersect (touching counts as
// intersecting). O(n log n) for typical rings: edges are swept by x.
bool IsSimpleRing(std::span<const Point2> ring);

}  // namespace fdm::slicer
