// Thick slabs and their sub-slabs (docs/METHOD.md, sections 3 to 5).
//
// The build is cut by planes L_max apart from its lowest point, and also at its key heights: the
// heights of horizontal faces (flat tops, bottoms, steps, ledges) and the build's top, so that a
// flat face is a layer boundary and a part ends at its drawn height. Every plane lies on the
// height grid (height_grid.h); a plane of the L_max spacing closer than the thinnest layer to a
// key height gives way to it, so slabs are between one thinnest layer and L_max plus one thinnest
// layer tall (shorter only between two key heights that close). In each slab, the contours just
// above the lower plane (C_L) are tested against those just below the upper plane (C_U) with the
// thesis' six tests in order: direct, orientation, multiple-part, proximity, indirect, virtual.
// Every pair records the test that decided it and how (certain, probable, impossible). The
// multiple-part test separates parts (input files), not shells: the shells of one file are one
// solid, and groups of one part whose footprints overlap in a slab are one sub-slab.
//
// Sub-slabs are the connected groups of: contours, the pieces of surface inside the slab that
// they cut (a contour belongs to the piece its facets lie on), each hole joined to the smallest
// outer contour enclosing it on its plane, the pieces of a void joined to its parent shell's, and
// the pairs the virtual test connected. So branching and merging fall into one sub-slab, a hole
// (or a cavity inside the slab) is laid at its outer's thickness, and no piece of surface is
// sliced by two sub-slabs. A piece of surface that no plane contour touches (a feature
// wholly inside the slab, shorter than L_max) becomes a sub-slab of its own: features are never
// lost.
//
// The indirect test ("a path over the surface, rising in z, from C_L to C_U") is answered by the
// pieces of surface: two contours lie on one piece when such a path exists inside the slab.
//
// Each sub-slab's steepness is the largest |n_z| over its contours (the thesis' rule) and over
// the non-horizontal facets of its surface inside the slab, so a bulge between the two planes
// cannot exceed the cusp tolerance unseen.
#pragma once

#include <cstdint>
#include <string_view>
#include <vector>

#include "fdm/common/result.h"
#include "fdm/mesh/mesh_loader.h"
#include "fdm/slicer/height_grid.h"
#include "fdm/slicer/plane_slicer.h"
#include "fdm/slicer/slicing_parameters.h"

namespace fdm::slicer {

enum class MatchTest { kDirect, kOrientation, kMultiplePart, kProximity, kIndirect, kVirtual };
enum class MatchOutcome { kCertain, kProbable, kImpossible };

std::string_view MatchTestName(MatchTest test);           // "direct", "orientation", ...
std::string_view MatchOutcomeName(MatchOutcome outcome);  // "certain", "probable", "impossible"

// The verdict on one (lower contour, upper contour) pair of a slab.
struct ContourPair {
  uint32_t lower = 0;
  uint32_t upper = 0;
  MatchTest decided_by = MatchTest::kDirect;
  MatchOutcome outcome = MatchOutcome::kImpossible;
};

enum class SubSlabKind {
  kThrough,        // contours on both planes
  kFeatureTop,     // contours only on the lower plane: the feature ends inside the slab
  kFeatureBottom,  // contours only on the upper plane: the feature starts inside the slab
  kInside,         // no contour on either plane: a feature wholly inside the slab
};

std::string_view SubSlabKindName(SubSlabKind kind);

// The direction the thin layers of a sub-slab are marched: away from the plane(s) its contours
// are on; both ways for sub-slabs joined only probably (virtual test) and for inside features.
enum class SliceDirection { kUp, kDown, kBoth };

std::string_view SliceDirectionName(SliceDirection direction);

struct SubSlab {
  std::vector<uint32_t> lower_contours;  // indices into Slab::lower
  std::vector<uint32_t> upper_contours;  // indices into Slab::upper
  std::vector<uint32_t> facets;          // its surface inside the slab (starts for thin slicing)
  SubSlabKind kind = SubSlabKind::kThrough;
  SliceDirection direction = SliceDirection::kUp;
  bool probable = false;            // some of its contours were joined by the virtual test only
  double max_abs_nz = 0.0;          // steepness, as described above
  int alpha = 1;                    // thin layers it needs on its own (local adaptive), calibrated
  uint32_t shell = mesh::kNoShell;  // the shell of its first outer contour (or first facet)
};

struct Slab {
  int64_t tick_lo = 0;  // its planes on the height grid
  int64_t tick_hi = 0;
  double z_lo_mm = 0.0;
  double z_hi_mm = 0.0;
  // The height the layers of the slab aim to end at: the drawn height of the key height its
  // upper plane stands for (which the grid may have rounded), else z_hi_mm.
  double z_hi_target_mm = 0.0;
  std::vector<Contour> lower;     // the section just above z_lo
  std::vector<Contour> upper;     // the section just below z_hi
  std::vector<int> lower_parent;  // for a hole: the enclosing outer in `lower`; else -1
  std::vector<int> upper_parent;
  std::vector<ContourPair> pairs;  // every lower x upper pair, with its verdict
  std::vector<SubSlab> sub_slabs;
};

// Two parts (input files) whose solids overlap: where, over the slab planes that cut both.
struct PartOverlap {
  uint32_t part_a = 0;
  uint32_t part_b = 0;
  mesh::Box3 bounds;  // of the overlap's sections, millimetres
};

struct SlabDecomposition {
  SlicingParameters params;
  double z0_mm = 0.0;                  // the build's lowest point: the first plane
  HeightGrid grid;                     // every plane lies on it
  std::vector<double> key_heights_mm;  // the horizontal faces' heights that are planes
  std::vector<Slab> slabs;
  uint64_t open_contours = 0;              // open polylines met (from holes in the mesh)
  std::vector<PartOverlap> part_overlaps;  // parts placed into each other (needs shell_part)
};

// The alpha of a sub-slab from its steepness: ceil((L_max / C_max) * |n_z|), clamped to
// [1, L_max / L_min], then rounded up to the nearest calibrated thickness (or the thinnest one).
int AlphaFor(double max_abs_nz, const SlicingParameters& params);

// Cuts `part` into slabs and sub-slabs. `shell_part` maps each shell to its input part (file);
// empty: every shell belongs to one part. InvalidArgument for invalid parameters,
// FailedPrecondition for an empty mesh.
Result<SlabDecomposition> DecomposeIntoSlabs(const mesh::PreparedMesh& part,
                                             const SlicingParameters& params,
                                             const std::vector<uint32_t>& shell_part = {});

// For each contour, the index of the smallest outer contour that encloses it, or -1 (outer
// contours, and holes that no outer encloses).
std::vector<int> NestContours(const std::vector<Contour>& contours);

}  // namespace fdm::slicer
