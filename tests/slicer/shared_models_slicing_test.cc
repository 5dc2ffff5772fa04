// The real STL files beside the project (../shared/models/stl-models), sliced: every closed
// model's deposited volume is within 1 % of its mesh volume under all three methods, plus the
// height bound where a model's height is not a sum of calibrated thicknesses (its top then lies
// up to half a grid tick off, and the volume moves with it). Prints the table. Skips when the
// folder is absent.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <iostream>

#include <fmt/format.h>
#include "fdm/common/units.h"
#include "fdm/mesh/mesh_loader.h"
#include "slicer_test_util.h"

namespace fdm::slicer {
namespace {

TEST(SharedModelsSlicing, ClosedModelsDepositTheirVolume) {
  const std::filesystem::path root(FDM_SHARED_MODELS);
  if (!std::filesystem::is_directory(root)) GTEST_SKIP() << "shared models not found at " << root;
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::recursive_directory_iterator(root)) {
    if (e.is_regular_file() && e.path().extension() == ".stl") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  std::string table = fmt::format("{:<40} {:>14} {:>9} {:>9} {:>9}  (deposit/mesh - 1, %)\n",
                                  "model", "mesh mm3", "uniform", "conv.", "local");
  int checked = 0;
  for (const auto& file : files) {
    Result<mesh::PreparedMesh> loaded = mesh::LoadMesh(file.string());
    if (!loaded || !loaded->watertight() || loaded->mesh.facets.empty()) continue;
    std::vector<PartPlacement> parts;
    parts.push_back({file.filename().string(), std::move(*loaded), {}});
    Result<Build> build = LayOutBuild(std::move(parts));
    if (!build) continue;  // larger than the envelope
    SlabDecomposition d = testing::Decompose(build->mesh, {}, build->shell_part);
    const mesh::Box3 box = mesh::Bounds(build->mesh.mesh);
    const double height = box.max.z - box.min.z;
    const double bound = 0.01 + 0.5 * d.grid.tick_mm / height;
    std::string row = fmt::format("{:<40}", std::filesystem::relative(file, root).string());
    double mesh_volume = 0.0;
    std::string cells;
    for (SlicingMethod m :
         {SlicingMethod::kUniform, SlicingMethod::kConventional, SlicingMethod::kLocal}) {
      BuildPlan plan = testing::Plan(build->mesh, d, m, build->shell_part);
      const PartSummary& s = plan.summary.parts.at(0);
      mesh_volume = s.mesh_volume_mm3;
      const double error = s.deposited_volume_mm3 / s.mesh_volume_mm3 - 1.0;
      EXPECT_LT(std::abs(error), bound) << file << " " << SlicingMethodName(m);
      cells += fmt::format(" {:>9.3f}", 100.0 * error);
    }
    table += row + fmt::format(" {:>14.4f}", mesh_volume) + cells + "\n";
    ++checked;
  }
  std::cout << table;
  EXPECT_GT(checked, 0);
}

}  // namespace
}  // namespace fdm::slicer
