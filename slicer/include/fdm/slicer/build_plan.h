// The build plan: every region (a sub-slab) with its thin layers, and the machine's z steps, for
// one slicing method (docs/METHOD.md, section 6).
//
// Each region fills its slab, from plane to plane, with a stack of calibrated layers
// (height_grid.h, FillSpan): under local adaptive slicing no thicker than its own slope-driven
// thickness L_max / alpha, under conventional adaptive no thicker than the thinnest such in its
// slab, under uniform slicing only the uniform thickness. A full slab takes alpha equal layers; a
// slab cut short by a key height (a flat face) takes the stack that ends on it exactly, or as
// near as calibrated thicknesses reach (at most half a tick off). A layer's contours are the
// section at its mid-height, so the error of a layer is symmetric about the surface, and they are
// found by marching from the facets of the region's own surface (no global search for starting
// facets). Where a region holds overlapping shells of one part, each layer is their union.
//
// The machine's z steps are the union of all layer tops. At each step only the regions whose
// layer ends there are deposited, each at its own thickness. Heights are integer ticks of the
// height grid, so layer tops of different regions that meet are exactly equal.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "fdm/common/result.h"
#include "fdm/mesh/mesh_loader.h"
#include "fdm/slicer/slab_decomposition.h"

namespace fdm::slicer {

// What part of its region's section a layer holds (local-split, split_layers.h).
enum class LayerRole : uint8_t {
  kWhole,     // the whole section (every method but local-split; local-split where no
              // interior stacks)
  kBand,      // the section minus the interior of the thick layer that spans it
  kInterior,  // a thick interior layer: what every thin layer it spans holds inside its band
};

struct Layer {
  int index = 0;     // 1 .. alpha, from the slab's lower plane up
  int64_t tick = 0;  // the layer top in plan ticks
  double z_top_mm = 0.0;
  double thickness_mm = 0.0;
  std::vector<Contour> contours;
  double area_mm2 = 0.0;  // net area: outer contours minus holes
  double perimeter_mm = 0.0;
  LayerRole role = LayerRole::kWhole;
};

struct Region {
  uint32_t id = 0;
  uint32_t slab = 0;
  uint32_t sub_slab = 0;  // index within the slab
  uint32_t part = 0;      // the part (input file) its shell belongs to
  double z_lo_mm = 0.0;
  double z_hi_mm = 0.0;
  int alpha = 1;              // the layers of its stack
  double thickness_mm = 0.0;  // its thickest layer (each Layer carries its own thickness)
  double max_abs_nz = 0.0;
  SubSlabKind kind = SubSlabKind::kThrough;
  SliceDirection direction = SliceDirection::kUp;
  bool probable = false;
  std::vector<MatchTest> formed_by;  // the tests that connected its contour pairs
  // Only the layers that hold material, by top; a thick interior layer follows the thin layer
  // whose top it shares.
  std::vector<Layer> layers;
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

// What one part (input file) was drawn as and what its layers deposit.
struct PartSummary {
  uint32_t part = 0;
  double mesh_volume_mm3 = 0.0;       // its closed shells' volumes (voids subtract)
  double deposited_volume_mm3 = 0.0;  // sum over its layers of area times thickness
  double mesh_z_min_mm = 0.0;         // its drawn extent in z
  double mesh_z_max_mm = 0.0;
  double built_top_mm = 0.0;  // the top of its highest layer
};

// The figures that compare methods.
struct PlanSummary {
  uint64_t machine_steps = 0;
  uint64_t layers = 0;           // layers deposited, all regions
  double area_passes_mm2 = 0.0;  // sum over layers of the layer's area
  double perimeter_mm = 0.0;     // sum over layers of contour length
  double worst_cusp_mm = 0.0;
  double worst_cusp_reachable_mm = 0.0;  // where |n_z| <= C_max / L_min (C_max is achievable)
  std::vector<PartSummary> parts;        // indexed by part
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
