// Builds planned by the pipeline (fdm::pipeline::RunJob) and replayed on the simulator: the
// deposit of the thesis' demo builds has the parts' volume, and the deposited sphere's cusps stay
// within C_max wherever the slicer could meet it. Verification runs against the pipeline's own
// placed mesh, so no placement is guessed.
#include <gtest/gtest.h>

#include <chrono>

#include "../roads/roads_test_util.h"
#include "fdm/mesh/mesh_generators.h"
#include "fdm/pipeline/pipeline.h"
#include "fdm/sim/machine.h"
#include "fdm/sim/replay.h"
#include "fdm/sim/verify.h"

namespace fdm::sim {
namespace {

pipeline::Job JobOf(std::vector<pipeline::JobPart> parts, const slicer::FlowModel& model) {
  pipeline::Job job;
  job.parts = std::move(parts);
  job.methods = {slicer::SlicingMethod::kLocal};
  job.profile.name = calibdb::kDefaultProfileName;
  job.profile.machine = "fdm1600 (Stratasys FDM 1600)";
  job.profile.calibration = calibdb::kDefaultFitUid;
  job.flow = &model;
  job.threads = 2;
  return job;
}

struct Built {
  pipeline::JobResult job;
  BuildReport report;
  VerifyResult verify;
};

// Plans `parts`, replays the program and verifies the deposit against the placed build.
void PlanReplayVerify(std::vector<pipeline::JobPart> parts, Built& out) {
  auto model = roads::testing::DefaultModel();
  ASSERT_TRUE(model);
  pipeline::Job job = JobOf(std::move(parts), *model);
  Result<pipeline::JobResult> r = pipeline::RunJob(job);
  ASSERT_TRUE(r) << r.error().ToString();
  out.job = std::move(*r);
  Machine machine(MachineModel::Fdm1600());
  const auto t0 = std::chrono::steady_clock::now();
  Result<ReplayOutcome> replay = ReplayProgram(out.job.methods[0].program.program, machine);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_TRUE(replay) << replay.error().ToString();
  ASSERT_FALSE(replay->fault) << replay->fault->message;
  out.report = machine.Report();
  EXPECT_TRUE(out.report.completed);
  EXPECT_LT(seconds, 30.0) << "replay took " << seconds << " s";
  VerifyOptions o;
  o.c_max_mm = job.params.c_max.mm();
  o.l_min_mm = job.params.l_min.mm();
  Result<VerifyResult> v = Verify(machine.deposit(), out.job.build.mesh.mesh, o);
  ASSERT_TRUE(v) << v.error().ToString();
  out.verify = *v;
}

TEST(SimBuild, TheDemoBuildsDepositHasTheMeshVolumeWithinTwoPercent) {
  Built b;
  PlanReplayVerify({{"A", "", mesh::MakeDemoPartA(64), std::nullopt},
                    {"B", "", mesh::MakeDemoPartB(64), std::nullopt}},
                   b);
  if (HasFatalFailure()) return;
  const double mesh = b.job.parts_volume_mm3;
  EXPECT_NEAR(b.verify.mesh_volume_mm3, mesh, 1e-6 * mesh);
  EXPECT_NEAR(b.report.deposited_volume_mm3, mesh, 0.02 * mesh)
      << "deposited " << b.report.deposited_volume_mm3 << " mm3 of " << mesh;
  // The machine's head speed from width, flow and thickness gives back the planner's volume
  // (flow x length / the profile's head speed) to the rounding of widths and flows.
  const double planned = b.job.methods[0].program.program.header.totals.volume_nl * 1e-3;
  EXPECT_NEAR(b.report.commanded_volume_mm3, planned, 0.005 * planned);
  EXPECT_NEAR(b.report.extruded_volume_mm3, planned, 0.005 * planned);
  // What lies outside the parts and what is missing are each small, not just their difference.
  EXPECT_LT(b.verify.excess_mm3, 0.02 * mesh);
  EXPECT_LT(b.verify.missing_mm3, 0.02 * mesh);
  // The build's layers: every thickness the pipeline laid was laid.
  EXPECT_EQ(b.report.layers_by_thickness_um.size(), b.report.widths_by_thickness_um.size());
  EXPECT_GE(b.report.layers_by_thickness_um.size(), 2u);
}

TEST(SimBuild, TheDepositedSpheresCuspsStayWithinCMaxWhereTheSlicerCanMeetIt) {
  Built b;
  PlanReplayVerify({{"sphere", "", mesh::MakeSphere({0, 0, 0}, 12.7, 20000), std::nullopt}}, b);
  if (HasFatalFailure()) return;
  const VerifyResult& v = b.verify;
  EXPECT_NEAR(v.reachable_nz, 0.00354 / 0.005, 1e-9);
  uint64_t stairs = 0;
  for (const CuspBin& bin : v.cusp_bins) {
    if (bin.nz_hi <= v.reachable_nz) stairs += bin.stairs;
  }
  EXPECT_GT(stairs, 50u);  // the check covers the sphere's sides, not a few stairs
  EXPECT_LE(v.max_reachable_cusp_mm, v.c_max_mm) << VerifyResultText(v);
  // The cusps are real stairs, not zero: steeper sides have shallower stairs but the thick
  // layers' sides reach at least half of C_max.
  EXPECT_GT(v.max_reachable_cusp_mm, 0.5 * v.c_max_mm);
  EXPECT_NEAR(v.volume_error_percent, 0.0, 1.0);
}

}  // namespace
}  // namespace fdm::sim
