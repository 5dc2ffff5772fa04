// Helpers shared by the slicer tests.
#pragma once

#include <unistd.h>

#include <gtest/gtest.h>
#include <string>

#include "../support/value_or_fail.h"
#include "fdm/common/units.h"
#include "fdm/mesh/mesh_generators.h"
#include "fdm/mesh/mesh_loader.h"
#include "fdm/slicer/build_layout.h"
#include "fdm/slicer/build_plan.h"
#include "fdm/slicer/slab_decomposition.h"

namespace fdm::slicer::testing {

using fdm::test_support::ValueOrFail;

// A path in the test temporary directory that no other test process uses at the same time.
inline std::string UniqueTempPath(const std::string& name) {
  return ::testing::TempDir() + name + "." + std::to_string(::getpid());
}

inline mesh::PreparedMesh Prepare(const mesh::Mesh& m) {
  return ValueOrFail(mesh::PrepareMesh(m, "generated"), "preparing a mesh");
}

inline SlabDecomposition Decompose(const mesh::PreparedMesh& p,
                                   const SlicingParameters& params = {},
                                   const std::vector<uint32_t>& shell_part = {}) {
  return ValueOrFail(DecomposeIntoSlabs(p, params, shell_part), "decomposing into slabs");
}

inline BuildPlan Plan(const mesh::PreparedMesh& p, const SlabDecomposition& d, SlicingMethod m,
                      const std::vector<uint32_t>& shell_part = {}) {
  return ValueOrFail(PlanLayers(p, d, m, shell_part), "planning layers");
}

inline constexpr double kIn = kMillimetresPerInch;

}  // namespace fdm::slicer::testing
