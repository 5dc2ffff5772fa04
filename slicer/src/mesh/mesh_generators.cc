#include "fdm/mesh/mesh_generators.h"
#include "fdm/common/units.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <cstddef>
#include <map>
#include <numbers>
#include <tuple>

namespace fdm::mesh {
namespace {

// A point in the plane of a polygon.
struct Point2 {
  double u = 0.0;
  double v = 0.0;
};

double Cross2(Point2 o, Point2 a, Point2 b) {
  return (a.u - o.u) * (b.v - o.v) - (a.v - o.v) * (b.u - o.u);
}

// True when `p` lies inside or on the counter-clockwise triangle (a, b, c).
bool InTriangle(Point2 p, Point2 a, Point2 b, Point2 c) {
  return Cross2(a, b, p) >= 0.0 && Cross2(b, c, p) >= 0.0 && Cross2(c, a, p) >= 0.0;
}

// Ear clipping of a simple counter-clockwise polygon without collinear vertices; returns
// counter-clockwise triangles of polygon indices.
std::vector<Facet> Triangulate(const std::vector<Point2>& polygon) {
  std::vector<uint32_t> ring(polygon.size());
  for (uint32_t i = 0; i < ring.size(); ++i) ring[i] = i;
  std::vector<Facet> triangles;
  while (ring.size() > 3) {
    size_t n = ring.size();
    bool clipped = false;
    for (size_t i = 0; i < n && !clipped; ++i) {
      uint32_t a = ring[(i + n - 1) % n];
      uint32_t b = ring[i];
      uint32_t c = ring[(i + 1) % n];
      if (Cross2(polygon[a], polygon[b], polygon[c]) <= 0.0) continue;  // reflex
      bool empty = true;
      for (uint32_t k : ring) {
        if (k == a || k == b || k == c) continue;
        if (InTriangle(polygon[k], polygon[a], polygon[b], polygon[c])) {
          empty = false;
          break;
        }
      }
      if (!empty) continue;
      triangles.push_back({a, b, c});
      ring.erase(ring.begin() + static_cast<std::ptrdiff_t>(i));
      clipped = true;
    }
    assert(clipped && "Triangulate: polygon is not simple and counter-clockwise");
    if (!clipped) break;
  }
  if (ring.size() == 3) triangles.push_back({ring[0], ring[1], ring[2]});
  return triangles;
}

// Merges vertices with identical coordinates and drops the unused ones; keeps first-seen order.
void MergeEqualVertices(Mesh& mesh) {
  std::map<std::tuple<double, double, double>, uint32_t> index;
  LargeVector<Vec3> merged;
  std::vector<uint32_t> remap(mesh.vertices.size());
  for (uint32_t i = 0; i < mesh.vertices.size(); ++i) {
    Vec3 p = mesh.vertices[i];
    auto [it, inserted] = index.try_emplace({p.x, p.y, p.z}, static_cast<uint32_t>(merged.size()));
    if (inserted) merged.push_back(p);
    remap[i] = it->second;
  }
  for (Facet& f : mesh.facets) {
    for (uint32_t& v : f) v = remap[v];
  }
  mesh.vertices = std::move(merged);
}

// The ring count r >= 3 whose facet count 4r(r - 1) is nearest `approx_facets`.
uint32_t SphereRings(uint32_t approx_facets) {
  uint64_t target = approx_facets;
  uint64_t r = 3;
  auto count = [](uint64_t k) { return 4 * k * (k - 1); };
  auto distance = [&](uint64_t k) {
    uint64_t c = count(k);
    return c > target ? c - target : target - c;
  };
  while (count(r) < target && distance(r + 1) < distance(r)) ++r;
  return static_cast<uint32_t>(r);
}

// The point at polar angle index i of `rings` and azimuth index j of `segments` on a sphere.
Vec3 SpherePoint(Vec3 center, double radius, uint32_t i, uint32_t rings, uint32_t j,
                 uint32_t segments) {
  double theta = std::numbers::pi * i / rings;
  double phi = 2.0 * std::numbers::pi * j / segments;
  return center + radius * Vec3{std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                                std::cos(theta)};
}

// A point on the circle of `radius` around the z axis through `center` at index j of `segments`.
Vec3 CirclePoint(Vec3 center, double radius, uint32_t j, uint32_t segments) {
  double phi = 2.0 * std::numbers::pi * j / segments;
  return center + Vec3{radius * std::cos(phi), radius * std::sin(phi), 0.0};
}

// Appends the two triangles of the counter-clockwise quad (a, b, c, d).
void AddQuad(Mesh& mesh, uint32_t a, uint32_t b, uint32_t c, uint32_t d) {
  mesh.facets.push_back({a, b, c});
  mesh.facets.push_back({a, c, d});
}

// The demonstration parts, built in inches and scaled to millimetres at the end.
//
// The plate's top is cut into two 1 x 1 in cells with a feature centred in each. A feature's
// footprint on the top is a closed polyline that passes through its points at 0, 90, 180 and
// 270 degrees (seen from its centre); each cell corner fans over the quarter of the footprint
// it faces, joined to the cell's side midpoints, so cells meet along the grid x in {0, 0.5, 1,
// 1.5, 2}, y in {0, 0.5, 1}. Equal points are merged at the end and triangles that collapse (a
// footprint that touches a cell side at its midpoint) are dropped.
class DemoPartBuilder {
 public:
  static constexpr double kTop = 0.25;     // the plate's top, in
  static constexpr double kFeature = 0.5;  // the features' height above the plate, in

  explicit DemoPartBuilder(uint32_t segments) : n_(std::max<uint32_t>(8, (segments + 3) / 4 * 4)) {}

  uint32_t segments() const { return n_; }

  uint32_t Vertex(double x, double y, double z) {
    mesh_.vertices.push_back({x, y, z});
    return static_cast<uint32_t>(mesh_.vertices.size() - 1);
  }
  void Triangle(uint32_t a, uint32_t b, uint32_t c) { mesh_.facets.push_back({a, b, c}); }

  // The plate without its top: bottom, and four sides whose top edges pass through the grid.
  void Plate() {
    const double xs[] = {0, 0.5, 1, 1.5, 2}, ys[] = {0, 0.5, 1};
    for (int i = 0; i + 1 < 5; ++i) {
      for (int j = 0; j + 1 < 3; ++j) {  // bottom, facing -z
        AddQuadAt({xs[i], ys[j], 0}, {xs[i], ys[j + 1], 0}, {xs[i + 1], ys[j + 1], 0},
                  {xs[i + 1], ys[j], 0});
      }
    }
    for (int i = 0; i + 1 < 5; ++i) {
      AddQuadAt({xs[i], 0, 0}, {xs[i + 1], 0, 0}, {xs[i + 1], 0, kTop}, {xs[i], 0, kTop});
      AddQuadAt({xs[i + 1], 1, 0}, {xs[i], 1, 0}, {xs[i], 1, kTop}, {xs[i + 1], 1, kTop});
    }
    for (int j = 0; j + 1 < 3; ++j) {
      AddQuadAt({0, ys[j + 1], 0}, {0, ys[j], 0}, {0, ys[j], kTop}, {0, ys[j + 1], kTop});
      AddQuadAt({2, ys[j], 0}, {2, ys[j + 1], 0}, {2, ys[j + 1], kTop}, {2, ys[j], kTop});
    }
  }

  // The top of the cell centred at (cx, 0.5) around `footprint` (counter-clockwise, footprint[k]
  // at angle 360 k / n degrees from the cell centre, n a multiple of 4).
  void CellTop(double cx, const std::vector<Point2>& footprint) {
    const size_t n = footprint.size(), q = n / 4;
    const double cy = 0.5;
    const Point2 corners[] = {
        {cx + 0.5, cy + 0.5}, {cx - 0.5, cy + 0.5}, {cx - 0.5, cy - 0.5}, {cx + 0.5, cy - 0.5}};
    const Point2 mids[] = {{cx + 0.5, cy}, {cx, cy + 0.5}, {cx - 0.5, cy}, {cx, cy - 0.5}};
    for (size_t k = 0; k < 4; ++k) {
      const uint32_t c = Vertex(corners[k].u, corners[k].v, kTop);
      auto at = [&](size_t i) {
        const Point2 p = footprint[i % n];
        return Vertex(p.u, p.v, kTop);
      };
      const Point2 m0 = mids[k], m1 = mids[(k + 1) % 4];
      // Counter-clockwise seen from above: the corner, then the footprint from its far end.
      Triangle(c, at(k * q), Vertex(m0.u, m0.v, kTop));
      for (size_t i = k * q; i < (k + 1) * q; ++i) Triangle(c, at(i + 1), at(i));
      Triangle(c, Vertex(m1.u, m1.v, kTop), at((k + 1) * q));
    }
  }

  // The plate, its top cut around the left and right cells' footprints.
  void PlateAround(const std::vector<Point2>& left, const std::vector<Point2>& right) {
    Plate();
    CellTop(0.5, left);
    CellTop(1.5, right);
  }

  // A straight feature of the features' height over `footprint`, capped flat.
  void Prism(const std::vector<Point2>& footprint, Point2 centre) {
    Wall(footprint, footprint, kTop + kFeature);
    Cap(footprint, centre, kTop + kFeature);
  }

  // A wall from the footprint at the plate's top to `upper` at height z (same point count).
  void Wall(const std::vector<Point2>& lower, const std::vector<Point2>& upper, double z) {
    const size_t n = lower.size();
    for (size_t i = 0; i < n; ++i) {
      const size_t j = (i + 1) % n;
      AddQuadAt({lower[i].u, lower[i].v, kTop}, {lower[j].u, lower[j].v, kTop},
                {upper[j].u, upper[j].v, z}, {upper[i].u, upper[i].v, z});
    }
  }

  // A flat cap at height z over `ring`, fanned from `centre`.
  void Cap(const std::vector<Point2>& ring, Point2 centre, double z) {
    const uint32_t c = Vertex(centre.u, centre.v, z);
    for (size_t i = 0; i < ring.size(); ++i) {
      const Point2 a = ring[i], b = ring[(i + 1) % ring.size()];
      Triangle(c, Vertex(a.u, a.v, z), Vertex(b.u, b.v, z));
    }
  }

  // Rings of a hemisphere of `radius` over the footprint circle at (cx, 0.5), to its pole.
  void Hemisphere(double cx, double radius) {
    const uint32_t rings = n_ / 4;
    std::vector<Point2> lower = Circle(cx, radius);
    double z_lower = kTop;
    for (uint32_t r = 1; r < rings; ++r) {
      const double a = std::numbers::pi / 2 * r / rings;
      const std::vector<Point2> upper = Circle(cx, radius * std::cos(a));
      const double z = kTop + radius * std::sin(a);
      for (size_t i = 0; i < n_; ++i) {
        const size_t j = (i + 1) % n_;
        AddQuadAt({lower[i].u, lower[i].v, z_lower}, {lower[j].u, lower[j].v, z_lower},
                  {upper[j].u, upper[j].v, z}, {upper[i].u, upper[i].v, z});
      }
      lower = upper;
      z_lower = z;
    }
    const uint32_t pole = Vertex(cx, 0.5, kTop + radius);
    for (size_t i = 0; i < n_; ++i) {
      const Point2 a = lower[i], b = lower[(i + 1) % n_];
      Triangle(Vertex(a.u, a.v, z_lower), Vertex(b.u, b.v, z_lower), pole);
    }
  }

  // A cone from the footprint circle at (cx, 0.5) to its apex.
  void Cone(double cx, double radius, double height) {
    const std::vector<Point2> base = Circle(cx, radius);
    const uint32_t apex = Vertex(cx, 0.5, kTop + height);
    for (size_t i = 0; i < n_; ++i) {
      const Point2 a = base[i], b = base[(i + 1) % n_];
      Triangle(Vertex(a.u, a.v, kTop), Vertex(b.u, b.v, kTop), apex);
    }
  }

  // n points of a circle at (cx, 0.5), the first at angle 0; the axis points are exact.
  std::vector<Point2> Circle(double cx, double radius) const {
    std::vector<Point2> p;
    for (uint32_t i = 0; i < n_; ++i) {
      double c = std::cos(2 * std::numbers::pi * i / n_),
             s = std::sin(2 * std::numbers::pi * i / n_);
      if (i % (n_ / 4) == 0) {
        const uint32_t k = i / (n_ / 4);
        c = k == 0 ? 1 : k == 2 ? -1 : 0;
        s = k == 1 ? 1 : k == 3 ? -1 : 0;
      }
      p.push_back({cx + radius * c, 0.5 + radius * s});
    }
    return p;
  }

  // n points of the square of half side `h` at (cx, 0.5): side midpoints on the axes, corners
  // between, each side divided evenly.
  std::vector<Point2> Square(double cx, double h) const {
    std::vector<Point2> p;
    const uint32_t q = n_ / 4;
    for (uint32_t k = 0; k < 4; ++k) {
      // Side k runs from the midpoint at angle 90 k through the corner to the next midpoint.
      const double ax = k == 0 ? 1 : k == 2 ? -1 : 0, ay = k == 1 ? 1 : k == 3 ? -1 : 0;
      const double bx = -ay, by = ax;  // a quarter turn on
      for (uint32_t i = 0; i < q; ++i) {
        const double t = 2.0 * i / q;  // 0 .. 2: midpoint, corner at 1, next midpoint
        const double u = t <= 1 ? ax + t * bx : ax + bx - (t - 1) * ax;
        const double v = t <= 1 ? ay + t * by : ay + by - (t - 1) * ay;
        p.push_back({cx + h * u, 0.5 + h * v});
      }
    }
    return p;
  }

  // Scales to millimetres, merges equal points and drops triangles that collapsed.
  Mesh Finish() && {
    for (Vec3& v : mesh_.vertices) v = v * kMillimetresPerInch;
    MergeEqualVertices(mesh_);
    std::erase_if(mesh_.facets,
                  [](const Facet& f) { return f[0] == f[1] || f[1] == f[2] || f[0] == f[2]; });
    return std::move(mesh_);
  }

 private:
  void AddQuadAt(Vec3 a, Vec3 b, Vec3 c, Vec3 d) {
    AddQuad(mesh_, Vertex(a.x, a.y, a.z), Vertex(b.x, b.y, b.z), Vertex(c.x, c.y, c.z),
            Vertex(d.x, d.y, d.z));
  }

  uint32_t n_;
  Mesh mesh_;
};

}  // namespace

Mesh MakeDemoPartA(uint32_t segments) {
  DemoPartBuilder b(segments);
  const auto boss = b.Circle(1.5, 0.25);
  b.PlateAround(b.Circle(0.5, 0.5), boss);
  b.Hemisphere(0.5, 0.5);
  b.Prism(boss, {1.5, 0.5});
  return std::move(b).Finish();
}

Mesh MakeDemoPartB(uint32_t segments) {
  DemoPartBuilder b(segments);
  const auto pillar = b.Square(0.5, 0.25);
  b.PlateAround(pillar, b.Circle(1.5, 0.5));
  b.Prism(pillar, {0.5, 0.5});
  b.Cone(1.5, 0.5, 0.5);
  return std::move(b).Finish();
}

Mesh MakeBlock(Vec3 min, Vec3 max) {
  assert(min.x < max.x && min.y < max.y && min.z < max.z);
  Mesh mesh;
  // Vertex i has bit 0 set for max.x, bit 1 for max.y, bit 2 for max.z.
  for (uint32_t i = 0; i < 8; ++i) {
    mesh.vertices.push_back(
        {(i & 1) ? max.x : min.x, (i & 2) ? max.y : min.y, (i & 4) ? max.z : min.z});
  }
  // Each face uses its in-plane axes u = axis + 1 and v = axis + 2 (cyclic), so u x v is +axis.
  // The diagonal always joins the face's (min u, min v) and (max u, max v) corners, so faces of
  // neighbouring blocks that lie in one plane are split the same way.
  for (uint32_t axis = 0; axis < 3; ++axis) {
    uint32_t bu = 1u << ((axis + 1) % 3);
    uint32_t bv = 1u << ((axis + 2) % 3);
    for (uint32_t side = 0; side < 2; ++side) {
      uint32_t base = side ? (1u << axis) : 0u;
      uint32_t c00 = base;
      uint32_t c10 = base | bu;
      uint32_t c11 = base | bu | bv;
      uint32_t c01 = base | bv;
      if (side) {
        AddQuad(mesh, c00, c10, c11, c01);
      } else {
        AddQuad(mesh, c00, c01, c11, c10);
      }
    }
  }
  return mesh;
}

uint32_t SphereFacetCount(uint32_t approx_facets) {
  uint32_t r = SphereRings(approx_facets);
  return 4 * r * (r - 1);
}

Mesh MakeSphere(Vec3 center, double radius, uint32_t approx_facets) {
  assert(radius > 0.0);
  uint32_t rings = SphereRings(approx_facets);
  uint32_t segments = 2 * rings;
  Mesh mesh;
  // Vertex 0 is the +z pole, then rings 1 .. rings - 1 of `segments` vertices, then the -z pole.
  mesh.vertices.push_back(center + Vec3{0.0, 0.0, radius});
  for (uint32_t i = 1; i < rings; ++i) {
    for (uint32_t j = 0; j < segments; ++j) {
      mesh.vertices.push_back(SpherePoint(center, radius, i, rings, j, segments));
    }
  }
  mesh.vertices.push_back(center - Vec3{0.0, 0.0, radius});
  uint32_t south = static_cast<uint32_t>(mesh.vertices.size() - 1);
  auto at = [&](uint32_t i, uint32_t j) { return 1 + (i - 1) * segments + j % segments; };
  for (uint32_t j = 0; j < segments; ++j) mesh.facets.push_back({0, at(1, j), at(1, j + 1)});
  for (uint32_t i = 1; i + 1 < rings; ++i) {
    for (uint32_t j = 0; j < segments; ++j) {
      AddQuad(mesh, at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
    }
  }
  for (uint32_t j = 0; j < segments; ++j) {
    mesh.facets.push_back({south, at(rings - 1, j + 1), at(rings - 1, j)});
  }
  return mesh;
}

Mesh MakeCylinder(Vec3 base_center, double radius, double height, uint32_t segments) {
  assert(radius > 0.0 && height > 0.0 && segments >= 3);
  Vec3 top_center = base_center + Vec3{0.0, 0.0, height};
  Mesh mesh;
  // Vertex 0 and 1 are the cap centres, then the bottom ring, then the top ring.
  mesh.vertices.push_back(base_center);
  mesh.vertices.push_back(top_center);
  for (uint32_t j = 0; j < segments; ++j) {
    mesh.vertices.push_back(CirclePoint(base_center, radius, j, segments));
  }
  for (uint32_t j = 0; j < segments; ++j) {
    mesh.vertices.push_back(CirclePoint(top_center, radius, j, segments));
  }
  auto bottom = [&](uint32_t j) { return 2 + j % segments; };
  auto top = [&](uint32_t j) { return 2 + segments + j % segments; };
  for (uint32_t j = 0; j < segments; ++j) {
    mesh.facets.push_back({0, bottom(j + 1), bottom(j)});
    mesh.facets.push_back({1, top(j), top(j + 1)});
    AddQuad(mesh, bottom(j), bottom(j + 1), top(j + 1), top(j));
  }
  return mesh;
}

Mesh MakeCone(Vec3 base_center, double radius, double height, uint32_t segments) {
  assert(radius > 0.0 && height > 0.0 && segments >= 3);
  Mesh mesh;
  // Vertex 0 is the base centre, 1 the apex, then the base ring.
  mesh.vertices.push_back(base_center);
  mesh.vertices.push_back(base_center + Vec3{0.0, 0.0, height});
  for (uint32_t j = 0; j < segments; ++j) {
    mesh.vertices.push_back(CirclePoint(base_center, radius, j, segments));
  }
  auto ring = [&](uint32_t j) { return 2 + j % segments; };
  for (uint32_t j = 0; j < segments; ++j) {
    mesh.facets.push_back({0, ring(j + 1), ring(j)});
    mesh.facets.push_back({ring(j), ring(j + 1), 1});
  }
  return mesh;
}

Mesh MakeTorus(Vec3 center, double major_radius, double minor_radius, uint32_t major_segments,
               uint32_t minor_segments) {
  assert(minor_radius > 0.0 && major_radius > minor_radius);
  assert(major_segments >= 3 && minor_segments >= 3);
  Mesh mesh;
  // Vertex j * minor_segments + k sits at azimuth index j and tube angle index k.
  for (uint32_t j = 0; j < major_segments; ++j) {
    double phi = 2.0 * std::numbers::pi * j / major_segments;
    for (uint32_t k = 0; k < minor_segments; ++k) {
      double alpha = 2.0 * std::numbers::pi * k / minor_segments;
      double rho = major_radius + minor_radius * std::cos(alpha);
      mesh.vertices.push_back(
          center + Vec3{rho * std::cos(phi), rho * std::sin(phi), minor_radius * std::sin(alpha)});
    }
  }
  auto at = [&](uint32_t j, uint32_t k) {
    return (j % major_segments) * minor_segments + k % minor_segments;
  };
  for (uint32_t j = 0; j < major_segments; ++j) {
    for (uint32_t k = 0; k < minor_segments; ++k) {
      AddQuad(mesh, at(j, k), at(j + 1, k), at(j + 1, k + 1), at(j, k + 1));
    }
  }
  return mesh;
}

Mesh MakeHollowBox(Vec3 min, Vec3 max, double wall) {
  assert(wall > 0.0);
  Vec3 w{wall, wall, wall};
  Mesh mesh = MakeBlock(min, max);
  Mesh inner = MakeBlock(min + w, max - w);
  for (uint32_t f = 0; f < inner.facets.size(); ++f) FlipFacet(inner, f);
  AppendMesh(mesh, inner);
  return mesh;
}

Mesh MakeTouchingBlocks(Vec3 min, double size) {
  assert(size > 0.0);
  Vec3 shift{size, 0.0, 0.0};
  Vec3 max = min + Vec3{size, size, size};
  Mesh mesh = MakeBlock(min, max);
  AppendMesh(mesh, MakeBlock(min + shift, max + shift));
  MergeEqualVertices(mesh);
  return mesh;
}

Mesh MakeExtrusionXZ(const std::vector<std::array<double, 2>>& polygon_xz, double y_min,
                     double y_max) {
  assert(polygon_xz.size() >= 3 && y_max > y_min);
  std::vector<Point2> polygon;
  for (const auto& p : polygon_xz) polygon.push_back({p[0], p[1]});
  const uint32_t n = static_cast<uint32_t>(polygon.size());
  Mesh mesh;
  // Vertices 0 .. n - 1 are the front cap (y = y_min), n .. 2n - 1 the back cap. Counter-
  // clockwise in (x, z) means the front cap's normal is x cross z = -y.
  for (double y : {y_min, y_max}) {
    for (Point2 p : polygon) mesh.vertices.push_back(Vec3{p.u, y, p.v});
  }
  for (const Facet& t : Triangulate(polygon)) {
    mesh.facets.push_back(t);                               // front, facing -y
    mesh.facets.push_back({t[0] + n, t[2] + n, t[1] + n});  // back, facing +y
  }
  for (uint32_t k = 0; k < n; ++k) {
    uint32_t next = (k + 1) % n;
    AddQuad(mesh, k, k + n, next + n, next);
  }
  return mesh;
}

Mesh MakeYBranch(Vec3 origin, double scale) {
  assert(scale > 0.0);
  std::vector<std::array<double, 2>> polygon = {{-1, 0}, {1, 0},  {1, 2},  {3, 5}, {1, 5},
                                                {0, 3},  {-1, 5}, {-3, 5}, {-1, 2}};
  for (auto& p : polygon) p = {origin.x + p[0] * scale, origin.z + p[1] * scale};
  return MakeExtrusionXZ(polygon, origin.y - scale, origin.y + scale);
}

Mesh MakeBowTie(Vec3 min, double size) {
  assert(size > 0.0);
  Vec3 shift{size, size, 0.0};
  Vec3 max = min + Vec3{size, size, size};
  Mesh mesh = MakeBlock(min, max);
  AppendMesh(mesh, MakeBlock(min + shift, max + shift));
  MergeEqualVertices(mesh);
  return mesh;
}

Mesh MakeSphereWithHoles(Vec3 center, double radius, uint32_t approx_facets, uint32_t holes) {
  Mesh mesh = MakeSphere(center, radius, approx_facets);
  if (holes == 0) return mesh;
  uint32_t rings = SphereRings(approx_facets);
  uint32_t segments = 2 * rings;
  // The first triangle of quad (i, j) touches rows i, i + 1 and columns j, j + 1; taking every
  // other band and every other column keeps the candidates vertex-disjoint.
  std::vector<uint32_t> candidates;
  for (uint32_t i = 1; i + 1 < rings; i += 2) {
    for (uint32_t j = 0; j < segments; j += 2) {
      candidates.push_back(segments + 2 * ((i - 1) * segments + j));
    }
  }
  assert(holes <= candidates.size() && "MakeSphereWithHoles: too many holes for the sphere");
  holes = std::min<uint32_t>(holes, static_cast<uint32_t>(candidates.size()));
  std::vector<uint32_t> chosen;
  for (uint64_t h = 0; h < holes; ++h) chosen.push_back(candidates[h * candidates.size() / holes]);
  RemoveFacets(mesh, std::move(chosen));
  return mesh;
}

void Translate(Mesh& mesh, Vec3 offset) {
  for (Vec3& v : mesh.vertices) v = v + offset;
}

void AppendMesh(Mesh& into, const Mesh& other) {
  uint32_t offset = static_cast<uint32_t>(into.vertices.size());
  into.vertices.insert(into.vertices.end(), other.vertices.begin(), other.vertices.end());
  for (const Facet& f : other.facets)
    into.facets.push_back({f[0] + offset, f[1] + offset, f[2] + offset});
}

}  // namespace fdm::mesh
