// Welding: turns a TriangleSoup into an indexed Mesh by merging corners that are the same point,
// then drops facets that no longer span a triangle (duplicated facets are found later, from the
// topology: see FindDuplicateFacets). Deterministic: the same soup always gives the
// same vertex and facet order (first occurrence wins).
#pragma once

#include <cstdint>
#include <memory>

#include "fdm/common/result.h"
#include "fdm/mesh/mesh.h"
#include "fdm/mesh/stl_reader.h"
#include "fdm/mesh/triangle_soup.h"

namespace fdm::mesh {

struct WeldOptions {
  // Corners closer than this (per axis, and in distance) are merged too. 0 merges only corners
  // with identical coordinates (-0 and +0 are the same).
  double tolerance_mm = 0.0;
};

// What welding changed, for the mesh report.
struct WeldReport {
  uint64_t facets_in = 0;
  uint64_t corners_in = 0;
  uint64_t vertices_exact = 0;                // unique points after exact welding
  uint64_t vertices_merged_by_tolerance = 0;  // further vertices removed by the tolerance
  uint64_t vertices_out = 0;
  uint64_t degenerate_facets_removed = 0;  // two or three corners became the same vertex
  uint64_t zero_area_facets = 0;           // three distinct but collinear vertices (kept)
  uint64_t facets_out = 0;
};

// Welds `soup`. InvalidArgument for a negative or non-finite tolerance.
Result<Mesh> WeldSoup(const TriangleSoup& soup, const WeldOptions& options, WeldReport* report);

// Welds facets as they arrive (from the STL reader, say) without a soup in between: exact
// welding happens in AddFacet, the tolerance merge and clean-up in Finish. Equivalent to
// WeldSoup over the same facets.
class Welder : public FacetSink {
 public:
  explicit Welder(uint64_t expected_facets = 0);
  ~Welder() override;

  void Reserve(uint64_t facets) override;
  void AddFacet(const Vec3& a, const Vec3& b, const Vec3& c) override;

  // The welded mesh. InvalidArgument for a bad tolerance, OutOfRange past 2^30 facets.
  // The welder is empty afterwards.
  Result<Mesh> Finish(const WeldOptions& options, WeldReport* report);

 private:
  class PointIndex;
  uint32_t Insert(const Vec3& p);

  Mesh mesh_;
  std::unique_ptr<PointIndex> index_;
  uint64_t facets_in_ = 0;
};

}  // namespace fdm::mesh
