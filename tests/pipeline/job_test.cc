// The pipeline as a library: progress, warnings and cancellation, determinism across runs and
// thread counts, flows from the model, the calibration block's z steps, volume and G-code of a
// build, a job that stops after slicing, parts placed into each other.
#include <gtest/gtest.h>

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <numbers>
#include <thread>

#include "fdm/calibdb/calibration_block.h"
#include "fdm/mesh/mesh_generators.h"
#include "fdm/pipeline/band_plan.h"
#include "fdm/pipeline/pipeline.h"
#include "pipeline_test_util.h"

namespace fdm::pipeline {
namespace {

using testing::DefaultModel;
using testing::DefaultProfile;

constexpr double kIn = 25.4;

Job SphereAndBlock(const slicer::FlowModel& model) {
  Job job;
  job.parts.push_back({"sphere", "", mesh::MakeSphere({0, 0, 0}, kIn / 2, 20000), std::nullopt});
  job.parts.push_back({"block", "", mesh::MakeBlock({0, 0, 0}, {kIn, kIn, kIn}), std::nullopt});
  job.profile = DefaultProfile();
  job.flow = &model;
  job.threads = 2;
  return job;
}

TEST(Job, ReportsProgressThroughEveryStageToTheEnd) {
  auto model = DefaultModel();
  ASSERT_TRUE(model);
  Job job = SphereAndBlock(*model);
  job.gcode = true;
  std::vector<std::pair<std::string, double>> seen;
  RunControl control;
  control.progress = [&](std::string_view stage, double f) {
    seen.push_back({std::string(stage), f});
  };
  Result<JobResult> r = RunJob(job, control);
  ASSERT_TRUE(r) << r.error().ToString();
  std::map<std::string, double> last;
  for (const auto& [stage, f] : seen) {
    EXPECT_GE(f, 0.0);
    EXPECT_LE(f, 1.0 + 1e-12);
    if (last.count(stage)) {
      EXPECT_GE(f, last[stage]) << stage;
    }
    last[stage] = f;
  }
  for (const char* stage :
       {"load", "slice", "slice local", "roads local", "program local", "gcode local"}) {
    ASSERT_TRUE(last.count(stage)) << stage;
    EXPECT_NEAR(last[stage], 1.0, 1e-9) << stage;
  }
  EXPECT_GT(seen.size(), 100u);  // the roads stage reports layer by layer
}

TEST(Job, CancelledFromAnotherThreadStopsBetweenLayersAndSaysSo) {
  auto model = DefaultModel();
  ASSERT_TRUE(model);
  Job job = SphereAndBlock(*model);
  CancelToken token;
  std::mutex m;
  std::condition_variable cv;
  bool roads_started = false;
  RunControl control;
  control.cancel = &token;
  double last_roads = 0.0;
  control.progress = [&](std::string_view stage, double f) {
    if (stage == "roads local") {
      last_roads = f;
      std::lock_guard<std::mutex> lock(m);
      roads_started = true;
      cv.notify_one();
    }
  };
  std::thread canceller([&] {
    std::unique_lock<std::mutex> lock(m);
    cv.wait(lock, [&] { return roads_started; });
    token.Cancel();
  });
  Result<JobResult> r = RunJob(job, control);
  canceller.join();
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code(), StatusCode::kCancelled);
  EXPECT_NE(r.error().message().find("cancelled during roads local"), std::string::npos)
      << r.error().message();
  EXPECT_LT(last_roads, 0.9);  // it stopped well before the end of the stage
}

TEST(Job, IdenticalJobsGiveByteIdenticalProgramsWhateverTheThreads) {
  auto model = DefaultModel();
  ASSERT_TRUE(model);
  Job job = SphereAndBlock(*model);
  job.methods = {slicer::SlicingMethod::kLocal, slicer::SlicingMethod::kUniform};
  Result<JobResult> a = RunJob(job);
  job.threads = 1;
  Result<JobResult> b = RunJob(job);
  ASSERT_TRUE(a && b);
  ASSERT_EQ(a->methods.size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    Result<std::vector<uint8_t>> fa = hwlink::EncodeProgramFile(a->methods[i].program.program);
    Result<std::vector<uint8_t>> fb = hwlink::EncodeProgramFile(b->methods[i].program.program);
    ASSERT_TRUE(fa && fb);
    EXPECT_EQ(*fa, *fb) << "method " << i;
    EXPECT_TRUE(hwlink::DecodeProgramFile(*fa).has_value());
  }
}

TEST(Job, EveryLaidRoadsFlowIsTheModelsAnswerForItsRegion) {
  auto model = DefaultModel();
  ASSERT_TRUE(model);
  Result<JobResult> r = RunJob(SphereAndBlock(*model));
  ASSERT_TRUE(r) << r.error().ToString();
  const MethodResult& m = r->methods.at(0);
  size_t checked = 0;
  for (const StepRoads& s : m.steps) {
    for (const RoadGroup& g : s.groups) {
      for (const roads::LaidRoad& lr : g.ordered.roads) {
        const slicer::LayerRef ref = g.layers.at(lr.layer);
        const double h = m.plan.regions[ref.region].layers[ref.layer].thickness_mm;
        Result<double> q = model->FlowRate(Length::Mm(h), Length::Mm(lr.road.width_mm));
        ASSERT_TRUE(q) << q.error().ToString();
        EXPECT_DOUBLE_EQ(lr.road.flow_mm3_per_s, *q);
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 1000u);
}

TEST(Job, SphereAndBlockLayTheirVolumeWithinTwoPercentAndTheGcodeMatches) {
  auto model = DefaultModel();
  ASSERT_TRUE(model);
  for (size_t part = 0; part < 2; ++part) {
    Job job = SphereAndBlock(*model);
    job.parts.erase(job.parts.begin() + static_cast<std::ptrdiff_t>(1 - part));
    job.gcode = true;
    job.methods = {slicer::SlicingMethod::kLocal, slicer::SlicingMethod::kConventional,
                   slicer::SlicingMethod::kUniform};
    Result<JobResult> r = RunJob(job);
    ASSERT_TRUE(r) << r.error().ToString();
    for (const MethodResult& m : r->methods) {
      SCOPED_TRACE(job.parts[0].name + " " +
                   std::string(slicer::SlicingMethodName(m.report.method)));
      EXPECT_NEAR(m.report.volume_mm3, r->parts_volume_mm3, 0.02 * r->parts_volume_mm3);
      const testing::ParsedGcode g = testing::ParseGcode(m.gcode);
      EXPECT_TRUE(g.errors.empty());
      const double d = job.profile.filament_diameter.mm();
      EXPECT_NEAR(g.total_e * std::numbers::pi * d * d / 4, m.report.volume_mm3,
                  1e-4 * m.report.volume_mm3);
      EXPECT_EQ(static_cast<uint64_t>(g.layer_comments), m.report.z_steps);
      EXPECT_LT(m.report.travel_mm, m.report.naive_travel_mm);
    }
  }
}

TEST(Job, CalibrationBlockGivesZStepsOfItsBandsThicknesses) {
  auto model = DefaultModel();
  ASSERT_TRUE(model);
  const calibdb::CalibrationBlockPlan block = calibdb::MakeCalibrationBlockPlan({});
  std::vector<LayerBandSpec> bands;
  roads::RoadOptions options;
  for (const calibdb::LayerBand& b : block.bands) {
    bands.push_back({b.thickness, b.layers});
    options.width_by_thickness.push_back({b.thickness, b.road_width});
  }
  Result<slicer::BuildPlan> plan =
      PlanFromBands({testing::Rectangle(0, 0, block.size_x.mm(), block.size_y.mm())}, bands);
  ASSERT_TRUE(plan) << plan.error().ToString();
  Result<PlanRoads> laid = LayPlanRoads(*plan, *model, options, 2, {}, "roads");
  ASSERT_TRUE(laid) << laid.error().ToString();
  Result<ProgramBuild> b = BuildProgram(laid->steps, DefaultProfile(), model->HeadSpeedMmPerS(),
                                        "calibration block", {});
  ASSERT_TRUE(b) << b.error().ToString();
  std::vector<hwlink::ZStep> z;
  for (const hwlink::Command& c : b->commands) {
    if (const auto* s = std::get_if<hwlink::ZStep>(&c)) z.push_back(*s);
  }
  ASSERT_EQ(z.size(), 36u + 24u + 18u + 12u);
  size_t i = 0;
  uint32_t previous = 0;
  for (const calibdb::LayerBand& band : block.bands) {
    for (int k = 0; k < band.layers; ++k, ++i) {
      const double h_um = band.thickness.mm() * 1000.0;
      EXPECT_NEAR(z[i].thickness_um, h_um, 0.5) << "z step " << i;
      EXPECT_NEAR(static_cast<double>(z[i].z_um - previous), h_um, 1.0) << "z step " << i;
      previous = z[i].z_um;
    }
  }
  EXPECT_NEAR(z.back().z_um, block.size_z.mm() * 1000.0, 0.5);
  // Every road of a band is laid at the band's width and the flow the model gives for it.
  const calibdb::LayerBand* band = nullptr;
  size_t roads = 0;
  for (const hwlink::Command& c : b->commands) {
    if (const auto* s = std::get_if<hwlink::ZStep>(&c)) {
      for (const calibdb::LayerBand& candidate : block.bands) {
        if (std::abs(candidate.thickness.mm() * 1000 - s->thickness_um) < 0.5) band = &candidate;
      }
    } else if (const auto* r = std::get_if<hwlink::Road>(&c)) {
      ASSERT_NE(band, nullptr);
      if (r->width_um != std::lround(band->road_width.mm() * 1000)) continue;  // gap fill
      Result<double> q = model->FlowRate(band->thickness, band->road_width);
      ASSERT_TRUE(q);
      EXPECT_EQ(r->flow_nl_s, std::lround(*q * 1000));
      ++roads;
    }
  }
  EXPECT_GT(roads, 90u * 50u);
}

TEST(Job, MissingPartFileIsNotFoundNamingIt) {
  auto model = DefaultModel();
  ASSERT_TRUE(model);
  Job job;
  job.parts.push_back({"missing.stl", "/nonexistent/missing.stl", std::nullopt, std::nullopt});
  job.profile = DefaultProfile();
  job.flow = model.get();
  Result<JobResult> r = RunJob(job);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code(), StatusCode::kNotFound);
  EXPECT_NE(r.error().message().find("/nonexistent/missing.stl"), std::string::npos);
}

// A job that stops after slicing (fdmctl slice) needs no flow model and no valid profile, lays
// no roads, and its plans are the slicer's own for the placed build.
TEST(Job, StoppedAfterSlicingNeedsNoFlowModelAndGivesTheSlicersPlans) {
  Job job;
  job.parts.push_back({"sphere", "", mesh::MakeSphere({0, 0, 0}, kIn / 2, 20000), std::nullopt});
  job.parts.push_back({"block", "", mesh::MakeBlock({0, 0, 0}, {kIn, kIn, kIn}), std::nullopt});
  job.methods = {slicer::SlicingMethod::kUniform, slicer::SlicingMethod::kConventional,
                 slicer::SlicingMethod::kLocal};
  job.roads = false;
  job.profile.liquefier_c = -1;  // not looked at
  Result<JobResult> r = RunJob(job);
  ASSERT_TRUE(r) << r.error().ToString();
  ASSERT_EQ(r->methods.size(), 3u);

  std::vector<slicer::PartPlacement> parts;
  for (const JobPart& p : job.parts) {
    Result<mesh::PreparedMesh> m = mesh::PrepareMesh(*p.mesh, p.name);
    ASSERT_TRUE(m) << m.error().ToString();
    parts.push_back({p.name, std::move(*m), std::nullopt});
  }
  Result<slicer::Build> build = slicer::LayOutBuild(std::move(parts));
  ASSERT_TRUE(build) << build.error().ToString();
  Result<slicer::SlabDecomposition> slabs =
      slicer::DecomposeIntoSlabs(build->mesh, job.params, build->shell_part);
  ASSERT_TRUE(slabs) << slabs.error().ToString();
  EXPECT_EQ(r->slabs.slabs.size(), slabs->slabs.size());
  for (size_t i = 0; i < job.methods.size(); ++i) {
    const MethodResult& m = r->methods[i];
    Result<slicer::BuildPlan> plan =
        slicer::PlanLayers(build->mesh, *slabs, job.methods[i], build->shell_part);
    ASSERT_TRUE(plan) << plan.error().ToString();
    EXPECT_EQ(m.plan.method, job.methods[i]);
    EXPECT_EQ(m.plan.summary.machine_steps, plan->summary.machine_steps);
    EXPECT_EQ(m.plan.summary.layers, plan->summary.layers);
    EXPECT_EQ(m.plan.regions.size(), plan->regions.size());
    EXPECT_DOUBLE_EQ(m.plan.summary.area_passes_mm2, plan->summary.area_passes_mm2);
    EXPECT_TRUE(m.steps.empty());
    EXPECT_TRUE(m.program.commands.empty());
    EXPECT_EQ(m.report.roads, 0u);
  }
}

Job TwoBlocksSixMillimetresApart() {
  Job job;
  for (double x : {0.0, 6.0}) {
    job.parts.push_back(
        {"block", "", mesh::MakeBlock({0, 0, 0}, {10, 10, 10}), mesh::Vec3{x, 0.0, 0.0}});
  }
  job.roads = false;
  return job;
}

TEST(Job, PartsPlacedIntoEachOtherAreRefusedUnlessTheirUnionIsAsked) {
  Job job = TwoBlocksSixMillimetresApart();
  Result<JobResult> refused = RunJob(job);
  ASSERT_FALSE(refused);
  EXPECT_EQ(refused.error().code(), StatusCode::kDataError);
  EXPECT_NE(refused.error().message().find("overlap"), std::string::npos)
      << refused.error().message();

  job.allow_overlap = true;
  Result<JobResult> united = RunJob(job);
  ASSERT_TRUE(united) << united.error().ToString();
  double deposited = 0.0;
  for (const slicer::PartSummary& p : united->methods.at(0).plan.summary.parts) {
    deposited += p.deposited_volume_mm3;
  }
  EXPECT_NEAR(deposited, 1600.0, 16.0);  // the union, laid once: 16 x 10 x 10 mm
}

// Warnings reach the caller as they are found, so a job that fails later has still shown them.
TEST(Job, WarningsAreReportedAsTheyAreFoundEvenWhenTheJobFailsLater) {
  Job job = TwoBlocksSixMillimetresApart();
  job.parts[0].mesh = mesh::MakeSphereWithHoles({5, 5, 5}, 5, 2000, 3);
  job.parts[1].corner_mm = mesh::Vec3{20, 0, 5};  // above the platform: refused by the layout
  std::vector<std::string> warnings;
  RunControl control;
  control.warning = [&](std::string_view w) { warnings.emplace_back(w); };
  Result<JobResult> r = RunJob(job, control);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message().find("above the platform"), std::string::npos)
      << r.error().message();
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("is not watertight"), std::string::npos) << warnings[0];
}

}  // namespace
}  // namespace fdm::pipeline
