// A sphere built by local and by local-split slicing, replayed on the simulator and verified
// against its mesh: the thick interior does not change the exterior, so the measured cusp of
// every |n_z| bin is the same to the micrometre, and both deposits hold the mesh's volume.
#include <gtest/gtest.h>

#include <cmath>

#include "fdm/mesh/mesh_generators.h"
#include "fdm/pipeline/pipeline.h"
#include "fdm/sim/machine.h"
#include "fdm/sim/replay.h"
#include "fdm/sim/verify.h"
#include "pipeline_test_util.h"

namespace fdm::pipeline {
namespace {

void ReplayAndVerify(const MethodResult& m, const JobResult& job, sim::VerifyResult& out) {
  sim::Machine machine(sim::MachineModel::Fdm1600());
  Result<sim::ReplayOutcome> replay = sim::ReplayProgram(m.program.program, machine);
  ASSERT_TRUE(replay) << replay.error().ToString();
  ASSERT_FALSE(replay->fault) << replay->fault->message;
  EXPECT_TRUE(machine.Report().completed);
  Result<sim::VerifyResult> v = sim::Verify(machine.deposit(), job.build.mesh.mesh, {});
  ASSERT_TRUE(v) << v.error().ToString();
  out = *v;
}

TEST(LocalSplitSim, TheSpheresMeasuredCuspIsLocalSlicingsWithTheThickInterior) {
  auto model = testing::DefaultModel();
  ASSERT_TRUE(model);
  Job job;
  job.parts = {{"sphere", "", mesh::MakeSphere({0, 0, 12.7}, 12.7, 5000), std::nullopt}};
  job.methods = {slicer::SlicingMethod::kLocal, slicer::SlicingMethod::kLocalSplit};
  job.profile = testing::DefaultProfile();
  job.flow = model.get();
  job.threads = 2;
  Result<JobResult> r = RunJob(job);
  ASSERT_TRUE(r) << r.error().ToString();
  ASSERT_EQ(r->methods.size(), 2u);
  sim::VerifyResult local, split;
  ReplayAndVerify(r->methods[0], *r, local);
  if (HasFatalFailure()) return;
  ReplayAndVerify(r->methods[1], *r, split);
  if (HasFatalFailure()) return;
  EXPECT_NEAR(split.max_reachable_cusp_mm, local.max_reachable_cusp_mm, 0.001)
      << sim::VerifyResultText(split);
  EXPECT_LE(split.max_reachable_cusp_mm, split.c_max_mm);
  ASSERT_EQ(split.cusp_bins.size(), local.cusp_bins.size());
  for (size_t i = 0; i < split.cusp_bins.size(); ++i) {
    SCOPED_TRACE(::testing::Message() << "|n_z| from " << split.cusp_bins[i].nz_lo);
    EXPECT_EQ(split.cusp_bins[i].stairs, local.cusp_bins[i].stairs);
    EXPECT_NEAR(split.cusp_bins[i].max_cusp_mm, local.cusp_bins[i].max_cusp_mm, 0.001);
  }
  EXPECT_NEAR(split.volume_error_percent, 0.0, 2.0);
  EXPECT_NEAR(local.volume_error_percent, 0.0, 2.0);
}

}  // namespace
}  // namespace fdm::pipeline
