// Verification of what was deposited against the part's mesh, column by column.
//
// For every cell of the deposit's grid over the mesh's and the deposit's xy extent, a vertical
// ray through the cell's centre crosses the mesh; the crossings (with their facets' normals)
// give the solid's z intervals there, the deposit's column gives what was laid.
//
// - Volume: the deposit's filled volume against the mesh's (divergence theorem); also the
//   volume laid outside the solid (excess) and the solid's volume left empty (missing), summed
//   per column.
// - Surface deviation: each span of the solid in a column is matched with the deposit's
//   outermost boundaries near it (the lowest bottom and the highest top of the deposited
//   intervals that reach within surface_window_mm of the span), so voids inside the deposit
//   (gaps between roads) are not surface; the deviation at each is the distance of the
//   deposit's surface point from the facet's plane, along its normal: (z_deposit - z_mesh)
//   |n_z|, positive where material sticks out. The largest is reported with its place.
//   Columns without a crossing count in the excess only.
// - Cusp height: the stair's height along the normal, the thesis' cusp. The sloped surface
//   points (0.02 < |n_z| < 0.999) are grouped by the layer whose top or bottom forms them (the
//   deposit's z there, to the micrometre), by facing (up or down) and by |n_z| in bins of 0.05;
//   a group's cusp is its largest deviation minus its smallest (peak to valley across the
//   stair). Horizontal faces have no stair and vertical ones none that columns can see.
//
// The mesh is placed with `offset_mm` added to its vertices (its place in the build).
//
// Thread-safety: pure.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "fdm/common/result.h"
#include "fdm/mesh/mesh.h"
#include "fdm/sim/deposit.h"

namespace fdm::sim {

struct VerifyOptions {
  mesh::Vec3 offset_mm{};
  double c_max_mm = 0.00354 * 25.4;  // the cusp tolerance the build was sliced for
  double l_min_mm = 0.005 * 25.4;    // its thinnest layer: C_max is reachable where
                                     // |n_z| <= C_max / L_min
  // Deposited material farther than this (in z) from a span of the solid in its column is not
  // that span's surface (it counts in the excess volume only).
  double surface_window_mm = 1.0;
};

struct CuspBin {
  double nz_lo = 0.0, nz_hi = 0.0;  // |n_z| range
  uint64_t points = 0;              // surface columns
  uint64_t stairs = 0;              // (layer, facing) groups
  double max_cusp_mm = 0.0;
  double mean_cusp_mm = 0.0;
  double max_deviation_mm = 0.0;  // largest |deviation| of its points
};

struct VerifyResult {
  double mesh_volume_mm3 = 0.0;
  double deposited_volume_mm3 = 0.0;
  double volume_error_percent = 0.0;  // (deposited - mesh) / mesh
  double excess_mm3 = 0.0;            // laid outside the solid
  double missing_mm3 = 0.0;           // solid left empty
  double max_deviation_mm = 0.0;      // largest |deviation| over all matched surface points
  mesh::Vec3 max_deviation_at_mm{};
  double max_deviation_nz = 0.0;
  uint64_t surface_points = 0;
  uint64_t inner_boundaries = 0;  // deposit tops and bottoms inside a span (voids)
  uint64_t columns = 0;
  std::vector<CuspBin> cusp_bins;      // |n_z| bins with points, ascending
  double reachable_nz = 0.0;           // C_max / L_min
  double max_reachable_cusp_mm = 0.0;  // largest cusp of a stair with every |n_z| within it
  double c_max_mm = 0.0;
};

// Where a part was built when nobody says: the offset that puts the mesh's volume centroid on
// the deposit's in x and y, and its lowest point on the platform. Unlike the bounding boxes,
// the centroids do not depend on how a mesh's facets or the deposit's cells fall.
mesh::Vec3 CentroidOffset(const Deposit& deposit, const mesh::Mesh& mesh);

// The result as a JSON object (docs/SIMULATOR.md gives the keys) and as a text table.
std::string VerifyResultJson(const VerifyResult& result);
std::string VerifyResultText(const VerifyResult& result);

// DataError when the mesh has no volume, or it and the deposit span more than 400 million
// columns (1 x 1 m at 0.05 mm).
Result<VerifyResult> Verify(const Deposit& deposit, const mesh::Mesh& mesh,
                            const VerifyOptions& options);

}  // namespace fdm::sim
