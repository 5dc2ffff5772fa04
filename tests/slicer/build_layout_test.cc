#include "fdm/slicer/build_layout.h"

#include <gtest/gtest.h>

#include "slicer_test_util.h"

namespace fdm::slicer {
namespace {

using testing::kIn;
using testing::Prepare;

TEST(BuildLayout, PlacesPartsInARowOnThePlatform) {
  std::vector<PartPlacement> parts;
  parts.push_back({"a", Prepare(mesh::MakeSphere({5, 5, 5}, 10, 2000)), {}});
  parts.push_back({"b", Prepare(mesh::MakeBlock({-3, -3, -3}, {7, 7, 7})), {}});
  Result<Build> b = LayOutBuild(std::move(parts));
  ASSERT_TRUE(b) << b.error().message();
  ASSERT_EQ(b->parts.size(), 2u);
  EXPECT_NEAR(b->parts[0].bounds_mm.min.x, 0.0, 1e-9);
  EXPECT_NEAR(b->parts[0].bounds_mm.min.z, 0.0, 1e-9);
  EXPECT_NEAR(b->parts[1].bounds_mm.min.x, b->parts[0].bounds_mm.max.x + 0.25 * kIn, 1e-9);
  EXPECT_NEAR(b->parts[1].bounds_mm.min.z, 0.0, 1e-9);
  ASSERT_EQ(b->shell_part.size(), 2u);
  EXPECT_EQ(b->shell_part[0], 0u);
  EXPECT_EQ(b->shell_part[1], 1u);
  EXPECT_TRUE(b->mesh.watertight());
}

TEST(BuildLayout, ExplicitCornersAndTouchingParts) {
  std::vector<PartPlacement> parts;
  parts.push_back({"a", Prepare(mesh::MakeBlock({0, 0, 0}, {10, 10, 10})), mesh::Vec3{0, 0, 0}});
  parts.push_back({"b", Prepare(mesh::MakeBlock({0, 0, 0}, {10, 10, 10})), mesh::Vec3{10, 0, 0}});
  Result<Build> b = LayOutBuild(std::move(parts));
  ASSERT_TRUE(b);
  EXPECT_EQ(b->mesh.shells.shells.size(), 2u);  // touching, not merged
  EXPECT_EQ(b->shell_part[1], 1u);
}

TEST(BuildLayout, ExplicitCornerMovesThePartsBoxCorner) {
  mesh::PreparedMesh sphere = Prepare(mesh::MakeSphere({0, 0, 0}, 10, 2000));
  const mesh::Box3 before = mesh::Bounds(sphere.mesh);
  std::vector<PartPlacement> parts;
  parts.push_back({"a", std::move(sphere), mesh::Vec3{30, 40, 0}});
  Result<Build> b = LayOutBuild(std::move(parts));
  ASSERT_TRUE(b);
  EXPECT_NEAR(b->parts[0].bounds_mm.min.x, 30, 1e-9);
  EXPECT_NEAR(b->parts[0].bounds_mm.min.y, 40, 1e-9);
  EXPECT_NEAR(b->parts[0].bounds_mm.min.z, 0, 1e-9);
  EXPECT_NEAR(b->parts[0].offset_mm.x, 30 - before.min.x, 1e-9);
}

TEST(BuildLayout, RefusesPartsOutsideTheEnvelope) {
  std::vector<PartPlacement> parts;
  parts.push_back({"big.stl", Prepare(mesh::MakeBlock({0, 0, 0}, {300, 10, 10})), {}});
  Result<Build> b = LayOutBuild(std::move(parts));
  ASSERT_FALSE(b);
  EXPECT_EQ(b.error().code(), StatusCode::kDataError);
  EXPECT_NE(b.error().message().find("big.stl"), std::string::npos);
  EXPECT_NE(b.error().message().find("outside the envelope"), std::string::npos);
  EXPECT_EQ(b.error().code(), StatusCode::kDataError);  // the data, not the command line
  EXPECT_FALSE(LayOutBuild({}));
}

TEST(BuildLayout, RefusesAPartAboveThePlatform) {
  std::vector<PartPlacement> parts;
  parts.push_back(
      {"float.stl", Prepare(mesh::MakeBlock({0, 0, 0}, {10, 10, 10})), mesh::Vec3{0, 0, 5}});
  Result<Build> b = LayOutBuild(std::move(parts));
  ASSERT_FALSE(b);
  EXPECT_EQ(b.error().code(), StatusCode::kDataError);
  EXPECT_NE(b.error().message().find("float.stl"), std::string::npos);
  EXPECT_NE(b.error().message().find("5.000mm above the platform"), std::string::npos)
      << b.error().message();
}

TEST(BuildLayout, OverlappingPartsAreFoundAndNamed) {
  // Two 10 mm blocks placed 4 mm into each other along x.
  std::vector<PartPlacement> parts;
  parts.push_back(
      {"a.stl", Prepare(mesh::MakeBlock({0, 0, 0}, {10, 10, 10})), mesh::Vec3{0, 0, 0}});
  parts.push_back(
      {"b.stl", Prepare(mesh::MakeBlock({0, 0, 0}, {10, 10, 10})), mesh::Vec3{6, 0, 0}});
  Build b = testing::ValueOrFail(LayOutBuild(std::move(parts)), "layout");
  SlabDecomposition d = testing::Decompose(b.mesh, {}, b.shell_part);
  ASSERT_EQ(d.part_overlaps.size(), 1u);
  const PartOverlap& o = d.part_overlaps[0];
  EXPECT_NEAR(o.bounds.min.x, 6, 1e-6);
  EXPECT_NEAR(o.bounds.max.x, 10, 1e-6);
  EXPECT_NEAR(o.bounds.min.z, 0, 1e-6);
  EXPECT_NEAR(o.bounds.max.z, 10, 0.0635 / 2);  // the top plane, on the height grid
  Status refused = OverlapError(b, d.part_overlaps);
  EXPECT_EQ(refused.code(), StatusCode::kDataError);
  EXPECT_NE(refused.message().find("'a.stl' and 'b.stl' overlap"), std::string::npos)
      << refused.message();
  EXPECT_NE(refused.message().find("x 6.000mm .. 10.000mm"), std::string::npos)
      << refused.message();
  // Their union, when asked for: one part, every layer 16 x 10 mm, laid once.
  std::vector<uint32_t> united = UniteOverlappingParts(b, d.part_overlaps);
  EXPECT_EQ(united, (std::vector<uint32_t>{0, 0}));
  SlabDecomposition one = testing::Decompose(b.mesh, {}, united);
  EXPECT_TRUE(one.part_overlaps.empty());
  BuildPlan plan = testing::Plan(b.mesh, one, SlicingMethod::kLocal, united);
  for (const Region& r : plan.regions) {
    for (const Layer& l : r.layers) EXPECT_NEAR(l.area_mm2, 160.0, 1e-6);
  }
}

TEST(BuildLayout, TouchingPartsDoNotOverlap) {
  std::vector<PartPlacement> parts;
  parts.push_back({"a", Prepare(mesh::MakeBlock({0, 0, 0}, {10, 10, 10})), mesh::Vec3{0, 0, 0}});
  parts.push_back({"b", Prepare(mesh::MakeBlock({0, 0, 0}, {10, 10, 10})), mesh::Vec3{10, 0, 0}});
  Build b = testing::ValueOrFail(LayOutBuild(std::move(parts)), "layout");
  EXPECT_TRUE(testing::Decompose(b.mesh, {}, b.shell_part).part_overlaps.empty());
}

}  // namespace
}  // namespace fdm::slicer
