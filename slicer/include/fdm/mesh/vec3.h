// Vec3 and Box3: the small 3-D value types of the mesh layer, in millimetres unless a name says
// otherwise. Plain aggregates; all operations are constexpr or inline and never allocate.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

namespace fdm::mesh {

struct Vec3 {
  double x = 0.0;
  double y = 0.0;
  double z = 0.0;

  constexpr double operator[](int axis) const { return axis == 0 ? x : axis == 1 ? y : z; }
  friend constexpr bool operator==(const Vec3&, const Vec3&) = default;
};

constexpr Vec3 operator+(Vec3 a, Vec3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
constexpr Vec3 operator-(Vec3 a, Vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
constexpr Vec3 operator-(Vec3 a) { return {-a.x, -a.y, -a.z}; }
constexpr Vec3 operator*(Vec3 a, double s) { return {a.x * s, a.y * s, a.z * s}; }
constexpr Vec3 operator*(double s, Vec3 a) { return a * s; }
constexpr Vec3 operator/(Vec3 a, double s) { return {a.x / s, a.y / s, a.z / s}; }
constexpr double Dot(Vec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
constexpr Vec3 Cross(Vec3 a, Vec3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline double Norm(Vec3 a) { return std::sqrt(Dot(a, a)); }
// The unit vector along `a`, or the zero vector when `a` is zero.
inline Vec3 Normalized(Vec3 a) {
  double n = Norm(a);
  return n > 0.0 ? a / n : Vec3{};
}
inline bool IsFinite(Vec3 a) {
  return std::isfinite(a.x) && std::isfinite(a.y) && std::isfinite(a.z);
}

// An axis-aligned box. Empty (min > max) until a point is added.
struct Box3 {
  Vec3 min{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
           std::numeric_limits<double>::infinity()};
  Vec3 max{-std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
           -std::numeric_limits<double>::infinity()};

  bool empty() const { return min.x > max.x; }
  void Add(Vec3 p) {
    min = {std::min(min.x, p.x), std::min(min.y, p.y), std::min(min.z, p.z)};
    max = {std::max(max.x, p.x), std::max(max.y, p.y), std::max(max.z, p.z)};
  }
  void Add(const Box3& b) {
    if (b.empty()) return;
    Add(b.min);
    Add(b.max);
  }
  Vec3 size() const { return empty() ? Vec3{} : max - min; }
  // True when `b` lies inside this box, boundaries included.
  bool Contains(const Box3& b) const {
    return !b.empty() && b.min.x >= min.x && b.min.y >= min.y && b.min.z >= min.z &&
           b.max.x <= max.x && b.max.y <= max.y && b.max.z <= max.z;
  }
};

}  // namespace fdm::mesh
