#include "fdm/slicer/plane_slicer.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace fdm::slicer {

using mesh::SideRef;

PlaneSlicer::PlaneSlicer(const mesh::PreparedMesh& part) : part_(part) {
  const auto& m = part.mesh;
  const size_t nf = m.facets.size();
  abs_nz_.resize(nf);
  z_min_.resize(nf);
  z_max_.resize(nf);
  visited_.assign(nf, 0);
  for (uint32_t f = 0; f < nf; ++f) {
    abs_nz_[f] = std::abs(mesh::FacetNormal(m, f).z);
    double a = m.corner(f, 0).z, b = m.corner(f, 1).z, c = m.corner(f, 2).z;
    z_min_[f] = std::min({a, b, c});
    z_max_[f] = std::max({a, b, c});
  }
}

bool PlaneSlicer::Above(uint32_t vertex) const {
  const double vz = part_.mesh.vertices[vertex].z;
  return side_ == SectionSide::kFromBelow ? vz >= z_ : vz > z_;
}

// The crossing point of edge (a, b), computed from the lower vertex index so that both facets
// of an edge give bit-identical points.
Point2 PlaneSlicer::EdgePoint(uint32_t a, uint32_t b) const {
  if (b < a) std::swap(a, b);
  const mesh::Vec3 p = part_.mesh.vertices[a], q = part_.mesh.vertices[b];
  // A vertex on the plane is the crossing itself, exactly (interpolating would be off by an ulp
  // and break the contour's dedup of repeated points).
  if (p.z == z_) return {p.x, p.y};
  if (q.z == z_) return {q.x, q.y};
  const double t = (z_ - p.z) / (q.z - p.z);
  return {p.x + t * (q.x - p.x), p.y + t * (q.y - p.y)};
}

int PlaneSlicer::ExitSide(uint32_t f) const {
  const mesh::Facet& v = part_.mesh.facets[f];
  for (int k = 0; k < 3; ++k) {
    if (!Above(v[k]) && Above(v[(k + 1) % 3])) return k;
  }
  return -1;
}

int PlaneSlicer::EntrySide(uint32_t f) const {
  const mesh::Facet& v = part_.mesh.facets[f];
  for (int k = 0; k < 3; ++k) {
    if (Above(v[k]) && !Above(v[(k + 1) % 3])) return k;
  }
  return -1;
}

Contour PlaneSlicer::March(uint32_t start) {
  const auto& facets = part_.mesh.facets;
  Contour c;
  c.shell = part_.shells.facet_shell[start];
  uint32_t cur = start;
  for (;;) {
    visited_[cur] = stamp_;
    const int k = ExitSide(cur);
    const mesh::Facet& v = facets[cur];
    c.points.push_back(EdgePoint(v[k], v[(k + 1) % 3]));
    c.facets.push_back(cur);
    const SideRef next = part_.topology.neighbor(cur, static_cast<uint32_t>(k));
    if (!next.valid() || visited_[next.facet()] == stamp_) {
      c.closed = next.valid() && next.facet() == start;
      break;
    }
    cur = next.facet();
  }
  if (c.closed) return c;
  // An open polyline: walk back from the start through entry sides to its beginning.
  std::vector<Point2> back_points;
  std::vector<uint32_t> back_facets;
  cur = start;
  for (;;) {
    const int k = EntrySide(cur);
    const mesh::Facet& v = facets[cur];
    back_points.push_back(EdgePoint(v[k], v[(k + 1) % 3]));
    const SideRef prev = part_.topology.neighbor(cur, static_cast<uint32_t>(k));
    if (!prev.valid() || visited_[prev.facet()] == stamp_) {
      back_facets.push_back(cur);
      break;
    }
    back_facets.push_back(cur);
    cur = prev.facet();
    visited_[cur] = stamp_;
  }
  std::reverse(back_points.begin(), back_points.end());
  std::reverse(back_facets.begin(), back_facets.end());
  back_points.insert(back_points.end(), c.points.begin(), c.points.end());
  back_facets.insert(back_facets.end(), c.facets.begin(), c.facets.end());
  c.points = std::move(back_points);
  c.facets = std::move(back_facets);
  return c;
}

// Points closer than this (millimetres) are one point: far below any machine's resolution, far
// above the round-off of interpolating along two edges that meet at a vertex.
constexpr double kSamePointMm = 1e-9;

bool Near(Point2 a, Point2 b) {
  return std::abs(a.x - b.x) <= kSamePointMm && std::abs(a.y - b.y) <= kSamePointMm;
}

// Drops repeated points (a contour through a vertex on the plane meets it once per facet
// around it; a plane grazing an apex meets it once per facet there) and computes the contour's
// measures.
void PlaneSlicer::Finish(Contour& c) const {
  size_t out = 0;
  for (size_t i = 0; i < c.points.size(); ++i) {
    if (out > 0 && Near(c.points[i], c.points[out - 1])) {
      c.facets[out - 1] = c.facets[i];
      continue;
    }
    c.points[out] = c.points[i];
    c.facets[out] = c.facets[i];
    ++out;
  }
  c.points.resize(out);
  c.facets.resize(out);
  while (c.closed && c.points.size() > 1 && Near(c.points.front(), c.points.back())) {
    c.points.pop_back();
    c.facets.front() = c.facets.back();
    c.facets.pop_back();
  }
  c.area_mm2 = c.closed ? SignedArea(c.points) : 0.0;
  c.bounds = BoundsOf(c.points);
  for (uint32_t f : c.facets) c.max_abs_nz = std::max(c.max_abs_nz, abs_nz_[f]);
}

std::vector<Contour> PlaneSlicer::Slice(double z, SectionSide side,
                                        std::span<const uint32_t> candidates) {
  z_ = z;
  side_ = side;
  if (++stamp_ == 0) {  // the stamp wrapped: clear the marks
    std::fill(visited_.begin(), visited_.end(), 0);
    stamp_ = 1;
  }
  std::vector<Contour> contours;
  for (uint32_t f : candidates) {
    if (visited_[f] == stamp_ || z_min_[f] > z || z_max_[f] < z) continue;
    if (ExitSide(f) < 0) continue;  // does not cross
    Contour c = March(f);
    Finish(c);
    // A closed ring that collapsed to fewer than three points has no area: drop it.
    if (c.closed && c.points.size() < 3) continue;
    contours.push_back(std::move(c));
  }
  return contours;
}

std::vector<Contour> PlaneSlicer::SliceAll(double z, SectionSide side) {
  if (by_z_min_.size() != z_min_.size()) {
    by_z_min_.resize(z_min_.size());
    std::iota(by_z_min_.begin(), by_z_min_.end(), 0u);
    std::sort(by_z_min_.begin(), by_z_min_.end(),
              [&](uint32_t a, uint32_t b) { return z_min_[a] < z_min_[b]; });
  }
  auto end = std::upper_bound(by_z_min_.begin(), by_z_min_.end(), z,
                              [&](double zz, uint32_t f) { return zz < z_min_[f]; });
  return Slice(z, side, std::span<const uint32_t>(by_z_min_.data(), end - by_z_min_.begin()));
}

}  // namespace fdm::slicer
