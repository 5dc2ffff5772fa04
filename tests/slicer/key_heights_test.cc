// Parts come out the size they were drawn: flat faces are layer boundaries, each slab piece is
// filled exactly by calibrated layers where they can reach it, and shells of one part are one
// solid that no layer covers twice.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numbers>

#include "fdm/slicer/contour_union.h"
#include "fdm/slicer/height_grid.h"
#include "slicer_test_util.h"

namespace fdm::slicer {
namespace {

using testing::Decompose;
using testing::kIn;
using testing::Plan;
using testing::Prepare;
using testing::ValueOrFail;

constexpr double kThinnest = 0.005 * kIn;

TEST(FillSpan, ExactStacksUseTheFewestLayers) {
  const std::vector<int64_t> thesis = {2, 3, 6};  // 0.005, 0.0075, 0.015 in in 0.0025 in ticks
  EXPECT_EQ(FillSpan(12, thesis), (std::vector<int64_t>{6, 6}));
  EXPECT_EQ(FillSpan(4, thesis), (std::vector<int64_t>{2, 2}));
  EXPECT_EQ(FillSpan(7, thesis), (std::vector<int64_t>{3, 2, 2}));
  EXPECT_EQ(FillSpan(9, thesis), (std::vector<int64_t>{6, 3}));
  EXPECT_EQ(FillSpan(3, thesis), (std::vector<int64_t>{3}));
}

TEST(FillSpan, WithoutAnExactStackTheNearestWins) {
  EXPECT_EQ(FillSpan(7, std::vector<int64_t>{2}), (std::vector<int64_t>{2, 2, 2}));
  EXPECT_EQ(FillSpan(1, std::vector<int64_t>{2, 3}), (std::vector<int64_t>{2}));  // never none
  EXPECT_EQ(FillSpan(5, std::vector<int64_t>{6}), (std::vector<int64_t>{6}));
  EXPECT_TRUE(FillSpan(0, std::vector<int64_t>{2}).empty());
}

TEST(HeightGrid, ThesisThicknessesGiveAQuarterThousandthGrid) {
  HeightGrid grid = ValueOrFail(HeightGrid::For(SlicingParameters{}, 1.0), "grid");
  EXPECT_EQ(grid.ticks_per_slab, 12);
  EXPECT_NEAR(grid.tick_mm, 0.0025 * kIn, 1e-12);
  EXPECT_EQ(grid.TickAt(1.0 + 0.25 * kIn), 100);
  EXPECT_EQ(grid.Ticks(Length::In(0.0075)), 3);
}

// What a plan built of one part: its top, its deposited volume, its mesh volume.
struct Built {
  BuildPlan plan;
  double top_mm = 0.0;
  double deposited_mm3 = 0.0;
  double mesh_mm3 = 0.0;
};

Built BuildOf(const mesh::Mesh& m, SlicingMethod method,
              const std::vector<uint32_t>& shell_part = {}) {
  mesh::PreparedMesh p = Prepare(m);
  Built b;
  b.plan = Plan(p, Decompose(p, {}, shell_part), method, shell_part);
  for (const PartSummary& s : b.plan.summary.parts) {
    b.top_mm = std::max(b.top_mm, s.built_top_mm);
    b.deposited_mm3 += s.deposited_volume_mm3;
    b.mesh_mm3 += s.mesh_volume_mm3;
  }
  return b;
}

double RelativeError(double got, double want) { return std::abs(got - want) / want; }

constexpr SlicingMethod kAllMethods[] = {SlicingMethod::kUniform, SlicingMethod::kConventional,
                                         SlicingMethod::kLocal};

TEST(KeyHeights, BlockBesideASphereEndsAtItsDrawnHeight) {
  std::vector<PartPlacement> parts;
  parts.push_back({"sphere", Prepare(mesh::MakeSphere({0, 0, 0}, 0.5 * kIn, 20000)), {}});
  parts.push_back({"block", Prepare(mesh::MakeBlock({0, 0, 0}, {kIn, kIn, kIn})), {}});
  Build build = ValueOrFail(LayOutBuild(std::move(parts)), "laying out the build");
  for (SlicingMethod method : kAllMethods) {
    BuildPlan plan =
        Plan(build.mesh, Decompose(build.mesh, {}, build.shell_part), method, build.shell_part);
    ASSERT_EQ(plan.summary.parts.size(), 2u);
    const PartSummary& block = plan.summary.parts[1];
    EXPECT_NEAR(block.built_top_mm - block.mesh_z_min_mm, kIn, 1e-3) << SlicingMethodName(method);
    EXPECT_LT(RelativeError(block.deposited_volume_mm3, block.mesh_volume_mm3), 0.005)
        << SlicingMethodName(method);
    const PartSummary& sphere = plan.summary.parts[0];
    EXPECT_LT(RelativeError(sphere.deposited_volume_mm3, sphere.mesh_volume_mm3), 0.01)
        << SlicingMethodName(method);
  }
}

TEST(KeyHeights, ThinDiskGetsTheStackNearestItsHeight) {
  // A 0.2 mm disk (a brim helper): the nearest calibrated stack is one 0.0075 in layer
  // (0.1905 mm), not one 0.015 in layer (0.381 mm).
  for (SlicingMethod method : {SlicingMethod::kConventional, SlicingMethod::kLocal}) {
    Built b = BuildOf(mesh::MakeCylinder({0, 0, 0}, 10, 0.2, 128), method);
    EXPECT_NEAR(b.top_mm, 0.2, kThinnest / 2) << SlicingMethodName(method);
    uint64_t layers = 0;
    for (const Region& r : b.plan.regions) {
      for (const Layer& l : r.layers) {
        EXPECT_NEAR(l.thickness_mm, 0.0075 * kIn, 1e-9);
        ++layers;
      }
    }
    EXPECT_EQ(layers, 1u);
    // The volume error is the height error's: 0.0095 mm of 0.2 mm.
    EXPECT_NEAR(b.deposited_mm3 / b.mesh_mm3, 0.1905 / 0.2, 0.005);
  }
}

TEST(KeyHeights, CubesEndWithinHalfTheThinnestLayer) {
  for (double size : {1.0, 2.0, 0.25 * kIn, 0.5 * kIn}) {
    for (SlicingMethod method : kAllMethods) {
      Built b = BuildOf(mesh::MakeBlock({0, 0, 0}, {size, size, size}), method);
      EXPECT_LE(std::abs(b.top_mm - size), kThinnest / 2 + 1e-9)
          << size << " mm, " << SlicingMethodName(method);
      EXPECT_LT(RelativeError(b.deposited_mm3, b.mesh_mm3), (kThinnest / 2) / size + 1e-9)
          << size << " mm, " << SlicingMethodName(method);
    }
  }
}

TEST(KeyHeights, StepsOnTheGridAreExact) {
  // A staircase: 0.25 in, then 0.4 in, then 0.55 in tall, each a height calibrated layers reach.
  mesh::Mesh m = mesh::MakeExtrusionXZ({{0, 0},
                                        {3 * kIn, 0},
                                        {3 * kIn, 0.55 * kIn},
                                        {2 * kIn, 0.55 * kIn},
                                        {2 * kIn, 0.4 * kIn},
                                        {kIn, 0.4 * kIn},
                                        {kIn, 0.25 * kIn},
                                        {0, 0.25 * kIn}},
                                       0, kIn);
  for (SlicingMethod method : kAllMethods) {
    Built b = BuildOf(m, method);
    EXPECT_NEAR(b.top_mm, 0.55 * kIn, 1e-6) << SlicingMethodName(method);
    EXPECT_LT(RelativeError(b.deposited_mm3, b.mesh_mm3), 0.005) << SlicingMethodName(method);
    // Every step height is a layer top of the region below it.
    std::map<int64_t, int> tops;
    for (const Region& r : b.plan.regions) {
      for (const Layer& l : r.layers) ++tops[l.tick];
    }
    for (double step : {0.25, 0.4}) {
      EXPECT_TRUE(tops.count(std::llround(step / 0.0025))) << step << " in";
    }
  }
}

// The largest area covered twice at one machine step by layers of one part, in mm^2.
double WorstDoubleCoverage(const BuildPlan& plan) {
  double worst = 0.0;
  for (const MachineStep& step : plan.steps) {
    std::map<uint32_t, std::vector<Contour>> by_part;
    std::map<uint32_t, double> summed;
    for (const LayerRef& ref : step.layers) {
      const Region& r = plan.regions[ref.region];
      const Layer& l = r.layers[ref.layer];
      summed[r.part] += l.area_mm2;
      for (const Contour& c : l.contours) by_part[r.part].push_back(c);
    }
    for (const auto& [part, contours] : by_part) {
      double united = 0.0;
      for (const Contour& c : UniteContours(contours)) united += c.area_mm2;
      worst = std::max(worst, summed[part] - united);  // Clipper rounds to 1 nm
    }
  }
  return worst;
}

mesh::Mesh PlateWithCone() {
  // A 2 x 1 x 0.25 in plate with a 45 degree cone standing on it: two touching shells.
  mesh::Mesh m = mesh::MakeBlock({0, 0, 0}, {2 * kIn, kIn, 0.25 * kIn});
  mesh::AppendMesh(m, mesh::MakeCone({kIn, 0.5 * kIn, 0.25 * kIn}, 0.4 * kIn, 0.4 * kIn, 256));
  return m;
}

TEST(KeyHeights, SolidsFewLayersTallAreOffByNoMoreThanTheirLayersAllow) {
  // A torus 2 mm slabs cut into layers of 1/3 mm (C_max allows no thicker on its round tube),
  // as the slicer fuzz target found it: 0.61 mm tall, so its two layers stand 0.67 mm and it
  // deposits 17 % more than its mesh. Its top is as near as whole thinnest layers reach; the
  // volume error shrinks with the height in layers, within the fuzz target's bound of
  // 1 % + 0.25 L_max / height, and is within 1 % once the torus is 20 layers tall.
  SlicingParameters params;
  params.l_max = Length::Mm(2);
  params.l_min = params.l_max / 6;
  params.c_max = Length::Mm(0.1);
  params.thicknesses = {params.l_max / 6, params.l_max / 4, params.l_max / 2};
  params.uniform_thickness = params.l_min;
  for (double scale : {1.0, 3.0, 10.0}) {
    const mesh::PreparedMesh p =
        Prepare(mesh::MakeTorus({0, 0, 0}, 3.06 * scale, 0.306 * scale, 24, 12));
    const SlabDecomposition d = Decompose(p, params);
    for (SlicingMethod method : kAllMethods) {
      const PartSummary s = Plan(p, d, method).summary.parts.at(0);
      const double height = s.mesh_z_max_mm - s.mesh_z_min_mm;
      EXPECT_LE(std::abs(s.built_top_mm - s.mesh_z_max_mm), params.l_min.mm() / 2 + 1e-9)
          << scale << " " << SlicingMethodName(method);
      const double error = RelativeError(s.deposited_volume_mm3, s.mesh_volume_mm3);
      EXPECT_LE(error, 0.01 + 0.25 * params.l_max.mm() / height)
          << scale << " " << SlicingMethodName(method);
      if (scale == 10.0) {
        EXPECT_LT(error, 0.01) << SlicingMethodName(method);
      }
    }
  }
}

TEST(OneSolidPerFile, ConeOnAPlateIsLaidOnce) {
  for (SlicingMethod method : kAllMethods) {
    Built b = BuildOf(PlateWithCone(), method);
    EXPECT_LT(WorstDoubleCoverage(b.plan), 1e-3) << SlicingMethodName(method);
    EXPECT_LT(RelativeError(b.deposited_mm3, b.mesh_mm3), 0.01) << SlicingMethodName(method);
    // The plate's top is a layer boundary: no layer spans 0.25 in.
    const int64_t plate_top = std::llround(0.25 / 0.0025);
    for (const Region& r : b.plan.regions) {
      for (const Layer& l : r.layers) {
        const int64_t bottom = l.tick - std::llround(l.thickness_mm / b.plan.tick_mm);
        EXPECT_FALSE(bottom < plate_top && l.tick > plate_top) << SlicingMethodName(method);
      }
    }
  }
}

TEST(OneSolidPerFile, OverlappingShellsOfOnePartAreUnited) {
  // A boss sunk halfway into a plate, as two overlapping shells of one file.
  mesh::Mesh m = mesh::MakeBlock({0, 0, 0}, {2 * kIn, kIn, 0.25 * kIn});
  mesh::AppendMesh(m, mesh::MakeCylinder({kIn, 0.5 * kIn, 0.1 * kIn}, 0.25 * kIn, 0.5 * kIn, 128));
  const double overlap = std::numbers::pi * std::pow(0.25 * kIn, 2) * 0.15 * kIn;
  for (SlicingMethod method : kAllMethods) {
    Built b = BuildOf(m, method);
    EXPECT_LT(WorstDoubleCoverage(b.plan), 1e-3) << SlicingMethodName(method);
    // The mesh volume counts the overlap twice; the deposit counts it once.
    EXPECT_LT(RelativeError(b.deposited_mm3, b.mesh_mm3 - overlap), 0.01)
        << SlicingMethodName(method);
  }
}

TEST(OneSolidPerFile, CoincidentCopiesOfSolidsAreLaidOnce) {
  // A file that lists its solids twice (an export that duplicated its bodies): a sphere, a cone,
  // a torus, a block, a hollow box (a void nested in it) and a block sunk into the first. Each
  // copy pairs within itself, so the copies stay separate shells, overlap, and are laid once.
  mesh::Mesh one = mesh::MakeSphere({0, 0, 0.2 * kIn}, 0.2 * kIn, 800);
  mesh::AppendMesh(one, mesh::MakeCone({kIn, 0, 0}, 0.2 * kIn, 0.3 * kIn, 23));
  mesh::AppendMesh(one, mesh::MakeTorus({2 * kIn, 0, 0}, 0.3 * kIn, 0.1 * kIn, 24, 12));
  mesh::AppendMesh(one, mesh::MakeBlock({0, kIn, 0}, {0.5 * kIn, 1.5 * kIn, 0.25 * kIn}));
  mesh::AppendMesh(one, mesh::MakeBlock({0.25 * kIn, 1.25 * kIn, 0.1 * kIn},
                                        {0.75 * kIn, 1.75 * kIn, 0.3 * kIn}));
  mesh::AppendMesh(
      one, mesh::MakeHollowBox({kIn, kIn, 0}, {1.5 * kIn, 1.5 * kIn, 0.5 * kIn}, 0.1 * kIn));
  mesh::Mesh twice = one;
  mesh::AppendMesh(twice, one);
  const mesh::PreparedMesh p = Prepare(twice);
  EXPECT_EQ(p.shells.shells.size(), 2 * Prepare(one).shells.shells.size());
  for (SlicingMethod method : kAllMethods) {
    const Built single = BuildOf(one, method);
    const Built b = BuildOf(twice, method);
    EXPECT_LT(WorstDoubleCoverage(b.plan), 1e-3) << SlicingMethodName(method);
    EXPECT_LT(RelativeError(b.deposited_mm3, single.deposited_mm3), 1e-6)
        << SlicingMethodName(method);
  }
}

TEST(OneSolidPerFile, OverlappingCapsThinnerThanHalfALayerAreLaidOnce) {
  // Two overlapping spheres whose tops reach 0.03 mm above a slab plane (0.060 in): the caps
  // lie below the first mid-height section, so each gets the one layer that holds the middle of
  // its material. A taller block beside them keeps their top from being a key height.
  const double l_max = 0.030 * kIn, r = (2 * l_max + 0.03) / 2;
  mesh::Mesh m = mesh::MakeSphere({0, 0, r}, r, 2000);
  mesh::AppendMesh(m, mesh::MakeSphere({0.1, 0.05, r}, r, 2000));
  mesh::AppendMesh(m, mesh::MakeBlock({5, 0, 0}, {6, 1, 3}));
  for (SlicingMethod method : kAllMethods) {
    const Built b = BuildOf(m, method);
    EXPECT_LT(WorstDoubleCoverage(b.plan), 1e-3) << SlicingMethodName(method);
  }
}

TEST(OneSolidPerFile, SolidsOverlappingOnlyBetweenTwoPlanesAreLaidOnce) {
  // Two tori side by side whose equators lie halfway up a slab: they overlap there (outer radius
  // 11.905 mm, centres 23.7 mm apart) but not on the slab's planes, 0.381 mm above and below,
  // where their sections reach 11.80 mm.
  const double r = 2.5 * 0.030 * kIn;  // the equator 2.5 slabs above the lowest point
  mesh::Mesh m = mesh::MakeTorus({0, 0, 0}, 10, r, 24, 12);
  mesh::AppendMesh(m, mesh::MakeTorus({23.7, 0, 0}, 10, r, 24, 12));
  for (SlicingMethod method : kAllMethods) {
    const Built b = BuildOf(m, method);
    EXPECT_LT(WorstDoubleCoverage(b.plan), 1e-3) << SlicingMethodName(method);
  }
}

TEST(KeyHeights, LocalSavingOnTheDemoStaysAtTheThesisFigure) {
  std::vector<PartPlacement> parts;
  parts.push_back({"sphere", Prepare(mesh::MakeSphere({0, 0, 0}, 0.5 * kIn, 20000)), {}});
  parts.push_back({"block", Prepare(mesh::MakeBlock({0, 0, 0}, {kIn, kIn, kIn})), {}});
  Build build = ValueOrFail(LayOutBuild(std::move(parts)), "laying out the build");
  SlabDecomposition d = Decompose(build.mesh, {}, build.shell_part);
  const double u =
      Plan(build.mesh, d, SlicingMethod::kUniform, build.shell_part).summary.area_passes_mm2;
  const double c =
      Plan(build.mesh, d, SlicingMethod::kConventional, build.shell_part).summary.area_passes_mm2;
  const double l =
      Plan(build.mesh, d, SlicingMethod::kLocal, build.shell_part).summary.area_passes_mm2;
  EXPECT_NEAR(100.0 * (c - l) / u, 29.2, 1.0);
}

}  // namespace
}  // namespace fdm::slicer
