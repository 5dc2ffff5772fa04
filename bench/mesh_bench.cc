// Mesh loading benchmarks: read + weld + topology (+ orientation) of generated spheres written
// as binary STL, at several sizes, to show the time per facet and its growth.
//
// Run: build/bin/mesh_bench --benchmark_filter=Load
#include <benchmark/benchmark.h>

#include <filesystem>
#include <string>

#include "fdm/mesh/mesh_generators.h"
#include "fdm/mesh/mesh_loader.h"
#include "fdm/mesh/stl_reader.h"
#include "fdm/mesh/stl_writer.h"
#include "fdm/mesh/weld.h"

namespace {

std::string SpherePath(uint32_t facets) {
  std::string path = (std::filesystem::temp_directory_path() /
                      ("fdm_bench_sphere_" + std::to_string(facets) + ".stl"))
                         .string();
  if (!std::filesystem::exists(path)) {
    auto st = fdm::mesh::WriteStlFile(path, fdm::mesh::MakeSphere({0, 0, 0}, 127, facets));
    if (!st.ok()) std::abort();
  }
  return path;
}

// The whole load: read, weld, topology, shells and orientation.
void BM_LoadMesh(benchmark::State& state) {
  std::string path = SpherePath(static_cast<uint32_t>(state.range(0)));
  size_t facets = 0;
  for (auto _ : state) {
    auto part = fdm::mesh::LoadMesh(path);
    if (!part) state.SkipWithError(part.error().message().c_str());
    facets = part->mesh.facets.size();
    benchmark::DoNotOptimize(part->topology.edge_count());
  }
  state.counters["facets"] = static_cast<double>(facets);
  state.counters["facets_per_s"] = benchmark::Counter(
      static_cast<double>(facets), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_LoadMesh)
    ->Arg(250'000)
    ->Arg(500'000)
    ->Arg(1'000'000)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The stages alone on the 1,000,000-facet sphere.
void BM_ReadStl(benchmark::State& state) {
  std::string path = SpherePath(1'000'000);
  for (auto _ : state) {
    auto file = fdm::mesh::ReadStlFile(path);
    benchmark::DoNotOptimize(file->soup.corners.data());
  }
}
BENCHMARK(BM_ReadStl)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Weld(benchmark::State& state) {
  auto file = fdm::mesh::ReadStlFile(SpherePath(1'000'000));
  for (auto _ : state) {
    auto mesh = fdm::mesh::WeldSoup(file->soup, {}, nullptr);
    benchmark::DoNotOptimize(mesh->vertices.data());
  }
}
BENCHMARK(BM_Weld)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Topology(benchmark::State& state) {
  auto file = fdm::mesh::ReadStlFile(SpherePath(1'000'000));
  auto mesh = fdm::mesh::WeldSoup(file->soup, {}, nullptr);
  for (auto _ : state) {
    auto topo = fdm::mesh::MeshTopology::Build(*mesh);
    benchmark::DoNotOptimize(topo.edge_count());
  }
}
BENCHMARK(BM_Topology)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_OrientShells(benchmark::State& state) {
  auto file = fdm::mesh::ReadStlFile(SpherePath(1'000'000));
  auto mesh = fdm::mesh::WeldSoup(file->soup, {}, nullptr);
  for (auto _ : state) {
    state.PauseTiming();
    fdm::mesh::Mesh m = *mesh;
    auto topo = fdm::mesh::MeshTopology::Build(m);
    state.ResumeTiming();
    auto shells = fdm::mesh::OrientShells(m, topo);
    benchmark::DoNotOptimize(shells.shells.size());
  }
}
BENCHMARK(BM_OrientShells)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
