#include "fdm/slicer/geometry2d.h"

#include <algorithm>
#include <vector>

namespace fdm::slicer {

double SignedArea(std::span<const Point2> ring) {
  if (ring.size() < 3) return 0.0;
  // Relative to the first point, for precision far from the origin.
  const Point2 o = ring[0];
  double twice = 0.0;
  for (size_t i = 1; i + 1 < ring.size(); ++i) {
    twice += (ring[i].x - o.x) * (ring[i + 1].y - o.y) - (ring[i + 1].x - o.x) * (ring[i].y - o.y);
  }
  return 0.5 * twice;
}

double Perimeter(std::span<const Point2> ring, bool closed) {
  double length = 0.0;
  for (size_t i = 0; i + 1 < ring.size(); ++i) {
    length += std::hypot(ring[i + 1].x - ring[i].x, ring[i + 1].y - ring[i].y);
  }
  if (closed && ring.size() > 2) {
    length += std::hypot(ring.front().x - ring.back().x, ring.front().y - ring.back().y);
  }
  return length;
}

Box2 BoundsOf(std::span<const Point2> ring) {
  Box2 b;
  for (const Point2& p : ring) b.Add(p);
  return b;
}

bool PointInRing(Point2 p, std::span<const Point2> ring) {
  bool inside = false;
  for (size_t i = 0, j = ring.size() - 1; i < ring.size(); j = i++) {
    const Point2 a = ring[i], b = ring[j];
    if ((a.y > p.y) != (b.y > p.y)) {
      double x = a.x + (p.y - a.y) * (b.x - a.x) / (b.y - a.y);
      if (p.x < x) inside = !inside;
    }
  }
  return inside;
}

namespace {

double Orient(Point2 a, Point2 b, Point2 c) {
  return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
}

bool OnSegment(Point2 a, Point2 b, Point2 p) {
  return std::min(a.x, b.x) <= p.x && p.x <= std::max(a.x, b.x) && std::min(a.y, b.y) <= p.y &&
         p.y <= std::max(a.y, b.y);
}

bool SegmentsIntersect(Point2 a, Point2 b, Point2 c, Point2 d) {
  double o1 = Orient(a, b, c), o2 = Orient(a, b, d), o3 = Orient(c, d, a), o4 = Orient(c, d, b);
  if (((o1 > 0 && o2 < 0) || (o1 < 0 && o2 > 0)) && ((o3 > 0 && o4 < 0) || (o3 < 0 && o4 > 0))) {
    return true;
  }
  return (o1 == 0 && OnSegment(a, b, c)) || (o2 == 0 && OnSegment(a, b, d)) ||
         (o3 == 0 && OnSegment(c, d, a)) || (o4 == 0 && OnSegment(c, d, b));
}

}  // namespace

bool IsSimpleRing(std::span<const Point2> ring) {
  const size_t n = ring.size();
  if (n < 3) return false;
  struct Span {
    double min_x, max_x;
    size_t edge;
  };
  std::vector<Span> spans(n);
  for (size_t i = 0; i < n; ++i) {
    Point2 a = ring[i], b = ring[(i + 1) % n];
    spans[i] = {std::min(a.x, b.x), std::max(a.x, b.x), i};
  }
  std::sort(spans.begin(), spans.end(),
            [](const Span& a, const Span& b) { return a.min_x < b.min_x; });
  for (size_t i = 0; i < n; ++i) {
    for (size_t j = i + 1; j < n && spans[j].min_x <= spans[i].max_x; ++j) {
      size_t e = spans[i].edge, f = spans[j].edge;
      if ((e + 1) % n == f || (f + 1) % n == e) continue;  // neighbours share a point
      if (SegmentsIntersect(ring[e], ring[(e + 1) % n], ring[f], ring[(f + 1) % n])) return false;
    }
  }
  return true;
}

}  // namespace fdm::slicer
