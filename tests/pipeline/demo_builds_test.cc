// The thesis' demonstration builds (Table 3.1): parts A and B as single closed shells, and builds
// 1 (A), 2 (B) and 3 (A and B side by side) by all four methods through the pipeline, checked on
// every layer: roads inside their region and covering it, perimeters not overlapping, every
// road's flow the model's answer for its region; the material laid within 2 % of the parts'
// volume; the G-code's E the program's volume.
#include <gtest/gtest.h>

#include <numbers>

#include "fdm/mesh/mesh_generators.h"
#include "fdm/mesh/mesh_loader.h"
#include "fdm/pipeline/pipeline.h"
#include "fdm/pipeline/report.h"
#include "fdm/roads/road_checks.h"
#include "pipeline_test_util.h"

namespace fdm::pipeline {
namespace {

constexpr double kIn3 = 25.4 * 25.4 * 25.4;

TEST(DemoParts, EachIsOneWeldedWatertightShellOfTheThesisVolume) {
  // Plate 0.5 in3; A: hemisphere (2/3) pi 0.5^3 and boss pi 0.25^2 0.5; B: pillar 0.25 x 0.5
  // and cone (1/3) pi 0.5^2 0.5.
  const double plate = 2 * 1 * 0.25;
  const double a = plate + 2.0 / 3 * std::numbers::pi * 0.125 + std::numbers::pi * 0.0625 * 0.5;
  const double b = plate + 0.25 * 0.5 + std::numbers::pi * 0.25 * 0.5 / 3;
  for (const auto& [mesh, volume, name] : {std::tuple{mesh::MakeDemoPartA(256), a, "A"},
                                           std::tuple{mesh::MakeDemoPartB(256), b, "B"}}) {
    Result<mesh::PreparedMesh> p = mesh::PrepareMesh(mesh, name);
    ASSERT_TRUE(p) << p.error().ToString();
    EXPECT_TRUE(p->watertight()) << name;
    EXPECT_EQ(p->report.open_edges, 0u) << name;
    EXPECT_EQ(p->report.nonmanifold_edges, 0u) << name;
    EXPECT_EQ(p->report.facets_flipped, 0u) << name;  // built consistently wound
    ASSERT_EQ(p->shells.shells.size(), 1u) << name;
    EXPECT_NEAR(p->shells.shells[0].volume_mm3 / kIn3, volume, 0.001 * volume) << name;
    const mesh::Box3 box = mesh::Bounds(p->mesh);
    EXPECT_NEAR(box.max.x - box.min.x, 2 * 25.4, 1e-9);
    EXPECT_NEAR(box.max.y - box.min.y, 25.4, 1e-9);
    EXPECT_NEAR(box.max.z - box.min.z, 0.75 * 25.4, 1e-9);
  }
}

Job DemoBuild(int build, const slicer::FlowModel& model) {
  Job job;
  if (build != 2) job.parts.push_back({"A", "", mesh::MakeDemoPartA(64), std::nullopt});
  if (build != 1) job.parts.push_back({"B", "", mesh::MakeDemoPartB(64), std::nullopt});
  job.methods = {slicer::SlicingMethod::kUniform, slicer::SlicingMethod::kConventional,
                 slicer::SlicingMethod::kLocal, slicer::SlicingMethod::kLocalSplit};
  job.profile = testing::DefaultProfile();
  job.flow = &model;
  job.gcode = true;
  job.threads = 2;
  return job;
}

TEST(DemoBuilds, EveryLayerOfEveryBuildAndMethodHoldsAndTheVolumeIsWithinTwoPercent) {
  auto model = testing::DefaultModel();
  ASSERT_TRUE(model);
  for (int build = 1; build <= 3; ++build) {
    Result<JobResult> r = RunJob(DemoBuild(build, *model));
    ASSERT_TRUE(r) << r.error().ToString();
    for (const MethodResult& m : r->methods) {
      const std::string method(slicer::SlicingMethodName(m.report.method));
      SCOPED_TRACE("build " + std::to_string(build) + ", " + method);
      const size_t layers = testing::ExpectEveryLayersRoadsHold(m, *model);
      EXPECT_EQ(layers, m.plan.summary.layers);
      EXPECT_NEAR(m.report.volume_mm3, r->parts_volume_mm3, 0.02 * r->parts_volume_mm3);
      const testing::ParsedGcode gcode = testing::ParseGcode(m.gcode);
      EXPECT_TRUE(gcode.errors.empty());
      const double d = testing::DefaultProfile().filament_diameter.mm();
      EXPECT_NEAR(gcode.total_e * std::numbers::pi * d * d / 4, m.report.volume_mm3,
                  1e-4 * m.report.volume_mm3);
    }
    // Local never costs more than conventional, which never costs more than uniform.
    std::optional<MethodComparison> cmp = CompareMethods(*r);
    ASSERT_TRUE(cmp);
    EXPECT_LE(cmp->time_pct[2], cmp->time_pct[1]);
    EXPECT_LE(cmp->time_pct[1], 100.0);
    EXPECT_LE(cmp->area_pct[2], cmp->area_pct[1]);
    // The thick interior only ever replaces thin passes.
    ASSERT_TRUE(cmp->split);
    EXPECT_LE(cmp->split->area_pct, cmp->area_pct[2]);
  }
}

}  // namespace
}  // namespace fdm::pipeline
