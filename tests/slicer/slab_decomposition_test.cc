#include "fdm/slicer/slab_decomposition.h"

#include <cmath>

#include <gtest/gtest.h>

#include "slicer_test_util.h"

namespace fdm::slicer {
namespace {

using testing::Decompose;
using testing::kIn;
using testing::Prepare;

TEST(Alpha, FollowsTheFormulaClampedAndCalibrated) {
  SlicingParameters p;
  EXPECT_EQ(AlphaFor(0.0, p), 2);     // 1 -> thickest calibrated layer 0.015in = 2 per slab
  EXPECT_EQ(AlphaFor(0.2, p), 2);     // ceil(8.47 * 0.2) = 2
  EXPECT_EQ(AlphaFor(0.3, p), 4);     // 3 -> 0.0075in
  EXPECT_EQ(AlphaFor(0.45, p), 4);    // ceil(3.81) = 4
  EXPECT_EQ(AlphaFor(0.5, p), 6);     // 5 -> 0.005in
  EXPECT_EQ(AlphaFor(0.7071, p), 6);  // 45 degrees
  EXPECT_EQ(AlphaFor(1.0, p), 6);     // clamped to L_max / L_min
  p.c_max = Length::In(0.005 * std::sqrt(2.0) / 2);
  EXPECT_EQ(AlphaFor(std::sqrt(2.0) / 2, p), 6);  // exactly 6: the epsilon keeps it from 7
}

TEST(SlabDecomposition, BlockWithVerticalWallsGetsAlphaTwoEverywhere) {
  mesh::PreparedMesh p = Prepare(mesh::MakeBlock({0, 0, 0}, {kIn, kIn, kIn}));
  SlabDecomposition d = Decompose(p);
  ASSERT_EQ(d.slabs.size(), 34u);  // 33 full slabs of 0.030 in, then 0.010 in up to the top
  for (const Slab& slab : d.slabs) {
    ASSERT_EQ(slab.sub_slabs.size(), 1u);
    EXPECT_EQ(slab.sub_slabs[0].alpha, 2);
  }
  // The first slab's lower contour is the bottom face, seen from above.
  EXPECT_EQ(d.slabs[0].lower.size(), 1u);
  EXPECT_EQ(d.slabs[0].sub_slabs[0].kind, SubSlabKind::kThrough);
  EXPECT_EQ(d.slabs[0].pairs.at(0).decided_by, MatchTest::kDirect);
  EXPECT_EQ(d.slabs[0].pairs.at(0).outcome, MatchOutcome::kCertain);
  // The top face at 1.000 in is a key height: the last slab ends there, cut through the walls.
  EXPECT_EQ(d.slabs.back().z_lo_mm, d.slabs[32].z_hi_mm);
  EXPECT_NEAR(d.slabs.back().z_lo_mm, 0.990 * kIn, 1e-9);
  EXPECT_EQ(d.slabs.back().z_hi_mm, kIn);
  EXPECT_EQ(d.slabs.back().sub_slabs[0].kind, SubSlabKind::kThrough);
}

TEST(SlabDecomposition, FortyFiveDegreeConeGetsAlphaSix) {
  mesh::PreparedMesh p = Prepare(mesh::MakeCone({0, 0, 0}, kIn, kIn, 256));
  SlabDecomposition d = Decompose(p);
  // A 1 in tall cone fills ceil(1 / 0.030) = 34 slabs, each with the cone's one sub-slab.
  ASSERT_EQ(d.slabs.size(), 34u);
  size_t checked = 0;
  for (const Slab& slab : d.slabs) {
    EXPECT_EQ(slab.sub_slabs.size(), 1u) << slab.z_lo_mm;
    for (const SubSlab& s : slab.sub_slabs) {
      EXPECT_EQ(s.alpha, 6) << slab.z_lo_mm;
      ++checked;
    }
  }
  EXPECT_EQ(checked, d.slabs.size());
}

TEST(SlabDecomposition, SphereAlphaByLatitudeFollowsTheFormula) {
  const double r = 2 * kIn;
  mesh::PreparedMesh p = Prepare(mesh::MakeSphere({0, 0, r}, r, 200000));
  SlicingParameters params;
  SlabDecomposition d = Decompose(p, params);
  int checked = 0;
  for (const Slab& slab : d.slabs) {
    ASSERT_EQ(slab.sub_slabs.size(), 1u);
    // On a sphere |n_z| = |z - centre| / r; the steepest point of a slab is the end nearer a pole.
    const double nz = std::min(
        1.0, std::max(std::abs(slab.z_lo_mm - r), std::abs(std::min(slab.z_hi_mm, 2 * r) - r)) / r);
    const int expected = AlphaFor(nz, params);
    const int got = slab.sub_slabs[0].alpha;
    // The facets' |n_z| differs from the sphere's by the faceting; only a slab whose ideal value
    // sits within that difference of a threshold may land on the neighbouring alpha.
    const double ratio = params.l_max / params.c_max;
    const bool near_threshold = std::abs(ratio * nz - std::round(ratio * nz)) < ratio * 0.01;
    if (!near_threshold) {
      EXPECT_EQ(got, expected) << "slab at z " << slab.z_lo_mm / kIn << " in, |n_z| " << nz;
      ++checked;
    }
  }
  EXPECT_GT(checked, static_cast<int>(d.slabs.size()) * 3 / 4);
}

TEST(SlabDecomposition, YBranchIsOneSubSlabWhereItSplits) {
  // Stem from z = 0 to 3 scale units, arms above; the crotch at z = 3 * scale.
  const double scale = 0.2 * kIn;
  mesh::PreparedMesh p = Prepare(mesh::MakeYBranch({0, 0, 0}, scale));
  SlabDecomposition d = Decompose(p);
  bool saw_split = false;
  for (const Slab& slab : d.slabs) {
    // Where one plane has the stem, one sub-slab; above the split, one per arm.
    const size_t expected = (slab.lower.size() == 1 || slab.upper.size() == 1)
                                ? 1u
                                : std::max(slab.lower.size(), slab.upper.size());
    ASSERT_EQ(slab.sub_slabs.size(), expected) << slab.z_lo_mm;
    if (slab.lower.size() == 1 && slab.upper.size() == 2) {
      saw_split = true;
      EXPECT_EQ(slab.sub_slabs[0].lower_contours.size(), 1u);
      EXPECT_EQ(slab.sub_slabs[0].upper_contours.size(), 2u);
      EXPECT_EQ(slab.sub_slabs[0].kind, SubSlabKind::kThrough);
    }
  }
  EXPECT_TRUE(saw_split);
}

TEST(SlabDecomposition, HollowBoxHoleMatchesItsOuter) {
  mesh::PreparedMesh p = Prepare(mesh::MakeHollowBox({0, 0, 0}, {kIn, kIn, kIn}, 0.2 * kIn));
  SlabDecomposition d = Decompose(p);
  const Slab& mid = d.slabs[d.slabs.size() / 2];
  ASSERT_EQ(mid.lower.size(), 2u);
  ASSERT_EQ(mid.sub_slabs.size(), 1u);  // outer and hole, one thickness
  EXPECT_EQ(mid.sub_slabs[0].lower_contours.size(), 2u);
  EXPECT_EQ(mid.sub_slabs[0].upper_contours.size(), 2u);
  int hole_pairs_by_orientation = 0;
  for (const ContourPair& pr : mid.pairs) {
    if (mid.lower[pr.lower].is_outer() != mid.upper[pr.upper].is_outer()) {
      EXPECT_EQ(pr.decided_by, MatchTest::kOrientation);
      EXPECT_EQ(pr.outcome, MatchOutcome::kImpossible);
      ++hole_pairs_by_orientation;
    } else {
      EXPECT_EQ(pr.outcome, MatchOutcome::kCertain);
    }
  }
  EXPECT_EQ(hole_pairs_by_orientation, 2);
}

TEST(SlabDecomposition, TouchingBlocksAreKeptApartByTheMultiplePartTest) {
  // Two blocks sharing a face, as two input files: the multiple-part test separates them.
  mesh::PreparedMesh p = Prepare(mesh::MakeTouchingBlocks({0, 0, 0}, 0.5 * kIn));
  ASSERT_EQ(p.shells.shells.size(), 2u);
  SlabDecomposition d = Decompose(p, {}, {0, 1});
  int multiple_part = 0;
  for (const Slab& slab : d.slabs) {
    ASSERT_EQ(slab.sub_slabs.size(), 2u);
    EXPECT_NE(slab.sub_slabs[0].shell, slab.sub_slabs[1].shell);
    for (const ContourPair& pr : slab.pairs) {
      if (slab.lower[pr.lower].shell != slab.upper[pr.upper].shell) {
        EXPECT_EQ(pr.decided_by, MatchTest::kMultiplePart);
        EXPECT_EQ(pr.outcome, MatchOutcome::kImpossible);
        ++multiple_part;
      }
    }
  }
  EXPECT_EQ(multiple_part, 2 * static_cast<int>(d.slabs.size()));
}

TEST(SlabDecomposition, TouchingShellsOfOneFileAreOneSolidButNotOneRegion) {
  // The same blocks as shells of one file: one part, so the multiple-part test does not apply;
  // their footprints only touch, so they stay two sub-slabs (nothing overlaps to lay twice).
  mesh::PreparedMesh p = Prepare(mesh::MakeTouchingBlocks({0, 0, 0}, 0.5 * kIn));
  SlabDecomposition d = Decompose(p);
  for (const Slab& slab : d.slabs) {
    ASSERT_EQ(slab.sub_slabs.size(), 2u);
    for (const ContourPair& pr : slab.pairs) {
      EXPECT_NE(pr.decided_by, MatchTest::kMultiplePart);
      if (slab.lower[pr.lower].shell != slab.upper[pr.upper].shell) {
        EXPECT_EQ(pr.outcome, MatchOutcome::kImpossible);
      }
    }
  }
}

TEST(SlabDecomposition, OverlappingShellsOfOneFileAreOneSubSlab) {
  // Two blocks of one file overlapping by half: one sub-slab per slab, and every layer is their
  // union (15 x 10 mm), never the two 10 x 10 mm sections laid over each other.
  mesh::Mesh m = mesh::MakeBlock({0, 0, 0}, {10, 10, 3.048});
  mesh::AppendMesh(m, mesh::MakeBlock({5, 0, 0}, {15, 10, 3.048}));
  mesh::PreparedMesh p = Prepare(m);
  ASSERT_EQ(p.shells.shells.size(), 2u);
  SlabDecomposition d = Decompose(p);
  for (const Slab& slab : d.slabs) EXPECT_EQ(slab.sub_slabs.size(), 1u);
  BuildPlan plan = testing::Plan(p, d, SlicingMethod::kLocal);
  int layers = 0;
  for (const Region& r : plan.regions) {
    for (const Layer& l : r.layers) {
      EXPECT_NEAR(l.area_mm2, 150.0, 1e-6);
      ++layers;
    }
  }
  EXPECT_EQ(layers, 8);  // 3.048 mm = 4 slabs of two 0.381 mm layers
  // As two files they stay apart (and the build would be refused as overlapping parts).
  SlabDecomposition apart = Decompose(p, {}, {0, 1});
  for (const Slab& slab : apart.slabs) EXPECT_EQ(slab.sub_slabs.size(), 2u);
}

TEST(SlabDecomposition, TorusRimAndHoleShareASubSlab) {
  mesh::PreparedMesh p = Prepare(mesh::MakeTorus({0, 0, 0.3 * kIn}, kIn, 0.3 * kIn, 128, 64));
  SlabDecomposition d = Decompose(p);
  for (const Slab& slab : d.slabs) {
    ASSERT_EQ(slab.sub_slabs.size(), 1u) << slab.z_lo_mm;
    const SubSlab& s = slab.sub_slabs[0];
    if (slab.lower.size() == 2) {
      EXPECT_EQ(s.lower_contours.size(), 2u);
    }
  }
}

// The slab of `d` whose lower plane is at `z_lo_mm`.
const Slab* SlabFrom(const SlabDecomposition& d, double z_lo_mm) {
  for (const Slab& slab : d.slabs) {
    if (std::abs(slab.z_lo_mm - z_lo_mm) < 1e-9) return &slab;
  }
  ADD_FAILURE() << "no slab starts at " << z_lo_mm << " mm";
  return nullptr;
}

TEST(SlabDecomposition, FeatureInsideOneSlabIsNotLost) {
  // Lenses with no horizontal face (a rhombus extruded along y, 3 mm wide) floating between the
  // planes of one 0.762 mm slab: no contour on either plane and no key height. The thinner one
  // also falls between the mid-layer sections of its region's 0.127 mm layers.
  for (auto [lo, hi] : {std::pair{0.85, 1.15}, std::pair{0.96, 1.06}}) {
    const double mid = 0.5 * (lo + hi);
    mesh::Mesh m = mesh::MakeBlock({0, 0, 0}, {20, 20, 0.762});
    mesh::AppendMesh(m, mesh::MakeExtrusionXZ({{5, mid}, {6.5, lo}, {8, mid}, {6.5, hi}}, 5, 8));
    mesh::AppendMesh(m, mesh::MakeBlock({15, 15, 0.762}, {20, 20, 3}));  // keeps the top above
    mesh::PreparedMesh p = Prepare(m);
    SlabDecomposition d = Decompose(p);
    const Slab* slab = SlabFrom(d, 0.762);
    ASSERT_NE(slab, nullptr);
    ASSERT_NEAR(slab->z_hi_mm, 1.524, 1e-9);
    int inside = 0;
    for (const SubSlab& s : slab->sub_slabs) {
      if (s.kind != SubSlabKind::kInside) continue;
      ++inside;
      EXPECT_EQ(s.shell, 1u);
      EXPECT_EQ(s.direction, SliceDirection::kBoth);
      EXPECT_FALSE(s.facets.empty());
    }
    EXPECT_EQ(inside, 1);
    BuildPlan plan = testing::Plan(p, d, SlicingMethod::kLocal);
    double area = 0;
    int layers = 0;
    for (const Region& r : plan.regions) {
      if (r.z_lo_mm != slab->z_lo_mm || r.kind != SubSlabKind::kInside) continue;
      ASSERT_FALSE(r.layers.empty()) << "lens from " << lo << " mm lost";
      area = std::max(area, r.layers[0].area_mm2);
      layers += static_cast<int>(r.layers.size());
    }
    EXPECT_GT(area, 0.0) << lo;
    if (lo == 0.96) {
      EXPECT_EQ(layers, 1);
      EXPECT_NEAR(area, 9.0, 1e-6);  // sectioned at the middle of its material: 3 x 3 mm
    }
  }
}

TEST(SlabDecomposition, CavityInsideOneSlabIsAHoleOfItsPart) {
  // A closed spherical cavity of 0.4 mm diameter between the planes of the slab 1.524 .. 2.286 mm
  // (it has no horizontal face, so it makes no key height).
  mesh::Mesh m = mesh::MakeBlock({0, 0, 0}, {10, 10, 5});
  mesh::AppendMesh(m, mesh::MakeSphere({5, 5, 1.9}, 0.2, 2000));  // OrientShells turns it inward
  mesh::PreparedMesh p = Prepare(m);
  ASSERT_TRUE(p.shells.shells[1].is_void());
  SlabDecomposition d = Decompose(p);
  const Slab* slab = SlabFrom(d, 1.524);
  ASSERT_NE(slab, nullptr);
  ASSERT_EQ(slab->sub_slabs.size(), 1u);  // the cavity joins the block's sub-slab
  BuildPlan plan = testing::Plan(p, d, SlicingMethod::kLocal);
  int holes = 0;
  for (const Region& r : plan.regions) {
    if (r.z_lo_mm != slab->z_lo_mm) continue;
    for (const Layer& l : r.layers) {
      const double z = l.z_top_mm - 0.5 * l.thickness_mm;
      if (z > 1.7 && z < 2.1) {
        EXPECT_LT(l.area_mm2, 100.0 - 0.001) << z;  // the section has the cavity as a hole
        EXPECT_GT(l.area_mm2, 100.0 - 0.2) << z;
        ++holes;
      } else {
        EXPECT_NEAR(l.area_mm2, 100.0, 1e-9) << z;
      }
    }
  }
  EXPECT_GE(holes, 2);
}

TEST(SlabDecomposition, VirtualTestJoinsContoursTheSurfaceDoesNotConnectInsideTheSlab) {
  // A hook profile (one shell): a lower arm and an upper arm over it, joined through a spine at
  // the side by bars below the slab's lower plane and above its upper plane. In the slab
  // 0.762 .. 1.524 mm the arms' contours overlap in xy, but no surface inside the slab joins
  // them: only the virtual test can, and only probably. The arms' end faces slope slightly, so
  // they are not key heights that would cut the slab.
  mesh::PreparedMesh p = Prepare(mesh::MakeExtrusionXZ({{0, 0},
                                                        {13, 0},
                                                        {13, 2.3},
                                                        {0, 2.3},
                                                        {0, 1.3},
                                                        {10, 1.25},
                                                        {10, 2.0},
                                                        {12, 2.0},
                                                        {12, 0.3},
                                                        {10, 0.3},
                                                        {10, 1.0},
                                                        {0, 1.05}},
                                                       0, 10));
  ASSERT_EQ(p.shells.shells.size(), 1u);
  SlabDecomposition d = Decompose(p);
  const Slab* found = SlabFrom(d, 0.762);
  ASSERT_NE(found, nullptr);
  const Slab& slab = *found;
  ASSERT_NEAR(slab.z_hi_mm, 1.524, 1e-9);
  ASSERT_EQ(slab.lower.size(), 2u);
  ASSERT_EQ(slab.upper.size(), 2u);
  auto arm = [](const std::vector<Contour>& cs) {
    return cs[0].bounds.max.x < 11 ? 0u : 1u;  // the arm is the contour left of x = 11
  };
  const uint32_t lower_arm = arm(slab.lower), upper_arm = arm(slab.upper);
  int virtual_probable = 0;
  for (const ContourPair& pr : slab.pairs) {
    if (pr.lower == lower_arm && pr.upper == upper_arm) {
      EXPECT_EQ(pr.decided_by, MatchTest::kVirtual);
      EXPECT_EQ(pr.outcome, MatchOutcome::kProbable);
      ++virtual_probable;
    } else if (pr.lower != lower_arm && pr.upper != upper_arm) {
      EXPECT_EQ(pr.outcome, MatchOutcome::kCertain);  // the spine
    } else {
      EXPECT_EQ(pr.outcome, MatchOutcome::kImpossible);
    }
  }
  EXPECT_EQ(virtual_probable, 1);
  ASSERT_EQ(slab.sub_slabs.size(), 2u);
  int probable = 0;
  for (const SubSlab& s : slab.sub_slabs) {
    if (!s.probable) continue;
    ++probable;
    EXPECT_EQ(s.direction, SliceDirection::kBoth);
    EXPECT_EQ(s.lower_contours, std::vector<uint32_t>{lower_arm});
    EXPECT_EQ(s.upper_contours, std::vector<uint32_t>{upper_arm});
  }
  EXPECT_EQ(probable, 1);
}

TEST(SlabDecomposition, RefusesImpossibleParameters) {
  mesh::PreparedMesh p = Prepare(mesh::MakeBlock({0, 0, 0}, {1, 1, 1}));
  SlicingParameters bad;
  bad.thicknesses = {Length::In(0.007)};
  Result<SlabDecomposition> d = DecomposeIntoSlabs(p, bad);
  ASSERT_FALSE(d);
  EXPECT_EQ(d.error().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(d.error().message().find("does not divide L_max"), std::string::npos);
  SlicingParameters inverted;
  inverted.l_min = Length::In(0.06);
  EXPECT_FALSE(DecomposeIntoSlabs(p, inverted));
  EXPECT_FALSE(DecomposeIntoSlabs(Prepare(mesh::Mesh{}), SlicingParameters{}));
}

}  // namespace
}  // namespace fdm::slicer
