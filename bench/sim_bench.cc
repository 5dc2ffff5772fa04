// The simulator's speed and memory.
//
//   build/bin/sim_bench
//
// BM_DepositRaster: a 50 x 50 mm layer of raster roads (0.5 mm wide, 0.48 mm apart, 0.254 mm
// thick) swept into a fresh deposit at 0.05 mm cells; `mm3_per_cpu_s` is the volume filled per
// CPU second. BM_ReplayDemoBuild: the thesis' demo build 3 (parts A and B, local method, planned
// once by the pipeline before timing) replayed through the machine; `mm3_per_cpu_s` is the
// deposited volume per CPU second of replay, `deposit_MiB` what the column model holds, and
// `peak_rss_MiB` the process's peak resident memory so far (planning included; for the replay
// alone run `/usr/bin/time -v build/bin/fdm-sim replay local.fdmprog` on the program
// `fdmctl plan` writes for the same parts).
#include <sys/resource.h>

#include <benchmark/benchmark.h>

#include <cstdio>

#include "fdm/calibdb/defaults.h"
#include "fdm/calibdb/stored_flow_model.h"
#include "fdm/mesh/mesh_generators.h"
#include "fdm/pipeline/pipeline.h"
#include "fdm/sim/deposit.h"
#include "fdm/sim/machine.h"
#include "fdm/sim/replay.h"

namespace {

using namespace fdm;

void BM_DepositRaster(benchmark::State& state) {
  double volume = 0.0;
  for (auto _ : state) {
    sim::Deposit d(0.05);
    for (double y = 0.25; y < 50.0; y += 0.48) d.AddSegment(0.25, y, 49.75, y, 0.5, 0.254, 0.254);
    volume = d.VolumeMm3();
    benchmark::DoNotOptimize(volume);
  }
  state.counters["mm3_per_cpu_s"] =
      benchmark::Counter(volume * static_cast<double>(state.iterations()),
                         benchmark::Counter::kIsRate);
}
BENCHMARK(BM_DepositRaster)->Unit(benchmark::kMillisecond);

const hwlink::ProgramFile* DemoProgram() {
  static const hwlink::ProgramFile* program = [] {
    auto model = calibdb::StoredFlowModel::FromCurves(calibdb::kDefaultProfileName,
                                                      calibdb::DefaultCurves());
    if (!model) return static_cast<hwlink::ProgramFile*>(nullptr);
    pipeline::Job job;
    job.parts = {{"A", "", mesh::MakeDemoPartA(64), std::nullopt},
                 {"B", "", mesh::MakeDemoPartB(64), std::nullopt}};
    job.profile.name = calibdb::kDefaultProfileName;
    job.profile.machine = "fdm1600 (Stratasys FDM 1600)";
    job.profile.calibration = calibdb::kDefaultFitUid;
    job.flow = model->get();
    Result<pipeline::JobResult> r = pipeline::RunJob(job);
    if (!r) {
      std::fprintf(stderr, "sim_bench: %s\n", r.error().ToString().c_str());
      return static_cast<hwlink::ProgramFile*>(nullptr);
    }
    return new hwlink::ProgramFile(r->methods[0].program.program);
  }();
  return program;
}

void BM_ReplayDemoBuild(benchmark::State& state) {
  const hwlink::ProgramFile* program = DemoProgram();
  if (program == nullptr) {
    state.SkipWithError("the demo build could not be planned");
    return;
  }
  sim::BuildReport report;
  for (auto _ : state) {
    sim::Machine machine(sim::MachineModel::Fdm1600());
    Result<sim::ReplayOutcome> r = sim::ReplayProgram(*program, machine);
    if (!r || r->fault) {
      state.SkipWithError("the replay failed");
      return;
    }
    report = machine.Report();
  }
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  state.counters["mm3_per_cpu_s"] = benchmark::Counter(
      report.deposited_volume_mm3 * static_cast<double>(state.iterations()),
      benchmark::Counter::kIsRate);
  state.counters["volume_mm3"] = report.deposited_volume_mm3;
  state.counters["deposit_MiB"] = report.deposit_bytes / 1048576.0;
  state.counters["peak_rss_MiB"] = usage.ru_maxrss / 1024.0;
  state.counters["simulated_s"] = report.total_time_s;
}
BENCHMARK(BM_ReplayDemoBuild)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
