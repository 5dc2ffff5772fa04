// Local adaptive slicing benchmarks on a 10 in sphere with the thesis' parameters: the time as
// the facet count doubles, and as the slab count doubles (L_max halved, with L_min, C_max and
// the calibrated thicknesses scaled alike so every slab keeps 2, 4 or 6 layers).
//
// Run: build/bin/slicer_bench
// Target (issue): 1,000,000 facets sliced (slabs, matching, sub-slabs, thin layers) in < 3 s.
#include <benchmark/benchmark.h>

#include <map>
#include <memory>

#include "fdm/mesh/mesh_generators.h"
#include "fdm/mesh/mesh_loader.h"
#include "fdm/slicer/build_plan.h"
#include "fdm/slicer/slab_decomposition.h"

namespace {

using namespace fdm;

const mesh::PreparedMesh& Sphere(uint32_t facets) {
  static std::map<uint32_t, std::unique_ptr<mesh::PreparedMesh>> cache;
  auto& slot = cache[facets];
  if (!slot) {
    const double r = Length::In(5).mm();
    auto part = mesh::PrepareMesh(mesh::MakeSphere({0, 0, r}, r, facets), "sphere");
    if (!part) std::abort();
    slot = std::make_unique<mesh::PreparedMesh>(std::move(*part));
  }
  return *slot;
}

void Slice(benchmark::State& state, const mesh::PreparedMesh& part,
           const slicer::SlicingParameters& params) {
  size_t steps = 0, slabs = 0;
  for (auto _ : state) {
    auto d = slicer::DecomposeIntoSlabs(part, params);
    auto plan = slicer::PlanLayers(part, *d, slicer::SlicingMethod::kLocal);
    steps = plan->steps.size();
    slabs = d->slabs.size();
    benchmark::DoNotOptimize(plan->summary.area_passes_mm2);
  }
  state.counters["facets"] = static_cast<double>(part.mesh.facets.size());
  state.counters["slabs"] = static_cast<double>(slabs);
  state.counters["z_steps"] = static_cast<double>(steps);
}

// Facet count doubling at the thesis' parameters (334 slabs).
void BM_LocalSliceByFacets(benchmark::State& state) {
  Slice(state, Sphere(static_cast<uint32_t>(state.range(0))), slicer::SlicingParameters{});
}
BENCHMARK(BM_LocalSliceByFacets)
    ->Arg(250'000)
    ->Arg(500'000)
    ->Arg(1'002'000)
    ->Arg(2'000'000)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// Slab count doubling on the 1,002,000-facet sphere: L_max = 0.060, 0.030, 0.015 in.
void BM_LocalSliceBySlabs(benchmark::State& state) {
  const double scale = static_cast<double>(state.range(0)) / 100.0;  // 2.0, 1.0, 0.5
  slicer::SlicingParameters p;
  p.l_max = p.l_max * scale;
  p.l_min = p.l_min * scale;
  p.c_max = p.c_max * scale;
  p.uniform_thickness = p.uniform_thickness * scale;
  for (Length& t : p.thicknesses) t = t * scale;
  Slice(state, Sphere(1'002'000), p);
}
BENCHMARK(BM_LocalSliceBySlabs)
    ->Arg(200)
    ->Arg(100)
    ->Arg(50)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
