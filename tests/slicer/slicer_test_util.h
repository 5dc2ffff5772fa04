// Helpers shared by the slicer tests.
#pragma once

#include <unistd.h>

#include <gtest/gtest.h>
#include <string>

#include <cstdlib>

#include "fdm/mesh/mesh_generators.h"
#include "fdm/mesh/mesh_loader.h"
#include "fdm/slicer/build_layout.h"
#include "fdm/slicer/build_plan.h"
#include "fdm/slicer/slab_decomposition.h"

namespace fdm::slicer::testing {

// A path in the test temporary directory that no other test process uses at the same time.
inline std::string UniqueTempPath(const std::string& name) {
  return ::testing::TempDir() + name + "." + std::to_string(::getpid());
}

inline mesh::PreparedMesh Prepare(const mesh::Mesh& m) {
  Result<mesh::PreparedMesh> p = mesh::PrepareMesh(m, "generated");
  if (!p) std::abort();
  return std::move(*p);
}

inline SlabDecomposition Decompose(const mesh::PreparedMesh& p,
                                   const SlicingParameters& params = {}) {
  Result<SlabDecomposition> d = DecomposeIntoSlabs(p, params);
  if (!d) std::abort();
  return std::move(*d);
}

inline BuildPlan Plan(const mesh::PreparedMesh& p, const SlabDecomposition& d, SlicingMethod m,
                      const std::vector<uint32_t>& shell_part = {}) {
  Result<BuildPlan> plan = PlanLayers(p, d, m, shell_part);
  if (!plan) std::abort();
  return std::move(*plan);
}

inline constexpr double kIn = 25.4;

}  // namespace fdm::slicer::testing
