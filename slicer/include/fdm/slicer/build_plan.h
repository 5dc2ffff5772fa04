// The build plan: every region (a sub-slab) with its thickness and thin layers, and the machine's
// z steps, for one slicing method (docs/METHOD.md, section 6).
//
// Each region lays alpha equal layers between its slab's planes. Uniform slicing gives every
// region the uniform thickness; conventional adaptive gives every region of a slab the thinnest
// thickness any sub-slab of that slab needs; local adaptive gives each region its own. A layer's
// contours are the section at its mid-height, so the error of a layer is symmetric about the
// surface, and they are found by marching from the facets of the region's own surface (no global
// search for starting facets).
//
// The machine's z steps are the union of all layer tops. At each step only the regions whose
// layer ends there are deposited, each at its own thickness. Heights are kept as integer ticks
// of L_max / (least common multiple of the layer counts), so layer tops of different regions
// that meet are exactly equal.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "fdm/common/result.h"
#include "fdm/mesh/mesh_loader.h"
#include "fdm/slicer/slab_decomposition.h"

namespace fdm::slicer {

struct Layer {
  int index = 0;     // 1 .. alpha, from the slab's lower plane up
  int64_t tick = 0;  // the layer top in plan ticks
  double z_top_mm = 0.0;
  double thickness_mm = 0.0;
  std::vector<Contour> contours;
  double area_mm2 = 0.0;  // net area: outer contours minus holes
  double perimeter_mm = 0.0;
};

struct Region {
  uint32_t id = 0;
  uint32_t slab = 0;
  uint32_t sub_slab = 0;  // index within the slab
  uint32_t part = 0;      // the part (input file) its shell belongs to
  double z_lo_mm = 0.0;
  double z_hi_mm = 0.0;
  int alpha = 1;
  double thickness_mm = 0.0;
  double max_abs_nz = 0.0;
  SubSlabKind kind = SubSlabKind::kThrough;
  SliceDirection direction = SliceDirection::kUp;
  bool probable = false;
  std::vector<MatchTest> formed_by;      // the tests that connected its contour pairs
  std::vector<Layer> layers;             // only the layers that hold material
  double worst_cusp_mm = 0.0;            // max thickness * |n_z| over its sloped surface
  double worst_cusp_reachable_mm = 0.0;  // the same where |n_z| <= C_max / L_min
};

struct LayerRef {
  uint32_t region = 0;
  uint32_t layer = 0;
};

struct MachineStep {
  int64_t tick = 0;
  double z_mm = 0.0;
  std::vector<LayerRef> layers;  // what is deposited with the nozzle at this height
};

// The figures that compare methods.
struct PlanSummary {
  uint64_t machine_steps = 0;
  uint64_t layers = 0;           // layers deposited, all regions
  double area_passes_mm2 = 0.0;  // sum over layers of the layer's area
  double perimeter_mm = 0.0;     // sum over layers of contour length
  double worst_cusp_mm = 0.0;
  double worst_cusp_reachable_mm = 0.0;  // where |n_z| <= C_max / L_min (C_max is achievable)
};

struct BuildPlan {
  SlicingMethod method = SlicingMethod::kLocal;
  SlicingParameters params;
  double z0_mm = 0.0;
  double tick_mm = 0.0;  // the height of one tick
  std::vector<Region> regions;
  std::vector<MachineStep> steps;
  PlanSummary summary;
};

// Lays the thin layers of every sub-slab of `slabs` by `method`. `shell_part` maps each shell of
// `part` to its input part (empty: every shell is part 0). REQUIRES: `slabs` was made from `part`.
Result<BuildPlan> PlanLayers(const mesh::PreparedMesh& part, const SlabDecomposition& slabs,
                             SlicingMethod method, const std::vector<uint32_t>& shell_part = {});

}  // namespace fdm::slicer
