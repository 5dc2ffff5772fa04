// Plane slicing by marching across the topology (Rock and Wozny): start at a facet that crosses
// the plane, intersect its crossing edge, and step to the neighbouring facet across the shared
// crossing edge until the start comes back. Marching along Z x N makes outer contours
// counter-clockwise seen from +z and holes clockwise, given outward-oriented shells.
//
// A vertex exactly on the plane is classified one consistent way, chosen by SectionSide: the
// section just below the plane counts such vertices as above it, the section just above counts
// them as below. So slicing a block exactly at its top face, at a vertex or along an edge gives
// the block's outline, never broken contours. An open mesh gives open polylines, flagged as such.
//
// Every contour vertex keeps the facet it came from, so |n_z| along the contour is known, and
// every contour keeps its shell.
//
// Thread-safety: a PlaneSlicer keeps scratch state; use one per thread.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "fdm/common/large_vector.h"
#include "fdm/mesh/mesh_loader.h"
#include "fdm/slicer/geometry2d.h"

namespace fdm::slicer {

// Which limit of the solid's cross-section a plane slice takes.
enum class SectionSide {
  kFromBelow,  // the section at z - epsilon: vertices on the plane count as above it
  kFromAbove,  // the section at z + epsilon: vertices on the plane count as below it
};

// One contour on a plane.
struct Contour {
  std::vector<Point2> points;    // millimetres; the first point is not repeated
  std::vector<uint32_t> facets;  // facets[i]: the facet the segment ending at points[i] lies on
  uint32_t shell = mesh::kNoShell;
  bool closed = true;     // false: an open polyline, from a hole in the mesh
  double area_mm2 = 0.0;  // signed: > 0 counter-clockwise (outer), < 0 clockwise (hole)
  Box2 bounds;
  double max_abs_nz = 0.0;  // the largest |n_z| of the facets it crosses

  bool is_outer() const { return area_mm2 > 0.0; }
};

class PlaneSlicer {
 public:
  // REQUIRES: `part` outlives the slicer and is not changed while it is used.
  explicit PlaneSlicer(const mesh::PreparedMesh& part);

  // The contours at height `z` through the facets in `candidates`, which must include every
  // facet that crosses the plane (others are skipped cheaply).
  std::vector<Contour> Slice(double z, SectionSide side, std::span<const uint32_t> candidates);

  // The same over every facet of the mesh (uses a z-sorted index; for tests and one-off slices).
  std::vector<Contour> SliceAll(double z, SectionSide side);

  // Per-facet data the slicer computed once: |n_z| and the facet's z range, in millimetres.
  double abs_nz(uint32_t facet) const { return abs_nz_[facet]; }
  double z_min(uint32_t facet) const { return z_min_[facet]; }
  double z_max(uint32_t facet) const { return z_max_[facet]; }
  const mesh::PreparedMesh& part() const { return part_; }

 private:
  bool Above(uint32_t vertex) const;
  Point2 EdgePoint(uint32_t a, uint32_t b) const;
  int ExitSide(uint32_t facet) const;   // the side running from below to above, or -1
  int EntrySide(uint32_t facet) const;  // the side running from above to below, or -1
  Contour March(uint32_t start);
  void Finish(Contour& c) const;

  const mesh::PreparedMesh& part_;
  LargeVector<double> abs_nz_;
  LargeVector<double> z_min_;
  LargeVector<double> z_max_;
  LargeVector<uint32_t> visited_;  // == stamp_ when visited in the current slice
  uint32_t stamp_ = 0;
  double z_ = 0.0;
  SectionSide side_ = SectionSide::kFromBelow;
  std::vector<uint32_t> by_z_min_;  // facets sorted by z_min, built on first SliceAll
};

}  // namespace fdm::slicer
