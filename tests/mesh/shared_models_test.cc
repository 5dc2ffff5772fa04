// Checks against the real STL files beside the project (../shared/models/stl-models). Every
// test here skips when that folder is absent.
#include <filesystem>
#include <map>

#include <gtest/gtest.h>

#include "fdm/mesh/mesh_loader.h"
#include "test_util.h"

namespace fdm::mesh {
namespace {

std::string Model(const std::string& relative) {
  return std::string(FDM_SHARED_MODELS) + "/" + relative;
}

#define SKIP_WITHOUT_MODELS()                            \
  if (!std::filesystem::is_directory(FDM_SHARED_MODELS)) \
  GTEST_SKIP() << "shared models not found at " << FDM_SHARED_MODELS

bool Contains(const std::string& haystack, const std::string& needle) {
  return haystack.find(needle) != std::string::npos;
}

TEST(SharedModels, GearwheelIsOneClosedShellWithItsEnclosedVolume) {
  SKIP_WITHOUT_MODELS();
  Result<PreparedMesh> p = LoadMesh(Model("objects/gearwheel.bin.stl"));
  ASSERT_TRUE(p) << p.error().message();
  ASSERT_EQ(p->shells.shells.size(), 1u);
  const Shell& s = p->shells.shells[0];
  EXPECT_TRUE(s.closed);
  EXPECT_TRUE(p->watertight());
  EXPECT_EQ(s.facet_count, 2444u);
  EXPECT_GT(s.volume_mm3, 0.0);
  EXPECT_NEAR(s.volume_mm3, testing::ZProjectedVolume(p->mesh), 1e-6 * s.volume_mm3);
}

TEST(SharedModels, AsciiAndBinaryGearwheelsHaveTheSameTopology) {
  SKIP_WITHOUT_MODELS();
  Result<PreparedMesh> a = LoadMesh(Model("objects/gearwheel.ascii.stl"));
  Result<PreparedMesh> b = LoadMesh(Model("objects/gearwheel.bin.stl"));
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->mesh.vertices.size(), b->mesh.vertices.size());
  EXPECT_EQ(a->mesh.facets, b->mesh.facets);
  EXPECT_EQ(a->topology.edge_count(), b->topology.edge_count());
  EXPECT_EQ(a->report.open_edges, b->report.open_edges);
  EXPECT_NEAR(a->shells.shells[0].volume_mm3, b->shells.shells[0].volume_mm3,
              1e-4 * b->shells.shells[0].volume_mm3);
}

TEST(SharedModels, GoodPolytopesAreWatertight) {
  SKIP_WITHOUT_MODELS();
  for (const char* name :
       {"cube.ascii.stl", "cube.bin.stl", "cubeLarge.ascii.stl", "tetrahedron.ascii.stl",
        "tetrahedron.bin.stl", "tetrahedron.min.ascii.stl", "tetrahedronIrregular.ascii.stl",
        "tetrahedronIrregular.bin.stl", "tetrahedronMinusZero.bin.stl", "unitCube.ascii.stl",
        "unitCube.binary.stl"}) {
    Result<PreparedMesh> p = LoadMesh(Model(std::string("polytopes/") + name));
    ASSERT_TRUE(p) << name << ": " << p.error().message();
    EXPECT_TRUE(p->watertight()) << name;
    EXPECT_EQ(p->shells.shells.size(), 1u) << name;
    EXPECT_GT(p->shells.shells[0].volume_mm3, 0.0) << name;
  }
}

// Each broken file either fails with a specific message or loads with a documented repair.
TEST(SharedModels, EveryBrokenFileGetsASpecificErrorOrADocumentedRepair) {
  SKIP_WITHOUT_MODELS();
  const std::map<std::string, std::string> errors = {
      {"empty.stl", "file is empty"},
      {"fourVertices.ascii.stl", "facet 1 has 4 vertices"},
      {"quad.ascii.stl", "facet 1 has 4 vertices"},
      {"twoVertices.ascii.stl", "facet 1 has 2 vertices"},
      {"incorrectFaceCounter.bin.stl", "declares 66 facets"},
      {"missingNormal.ascii.stl", "expected a number for the facet normal"},
  };
  const std::map<std::string, std::string> warnings = {
      {"missingEndsolid.ascii.stl", "without 'endsolid'"},
      {"notANumberNormal.ascii.stl", "stated normal is not a number"},
      {"solidNameMismatch.ascii.stl", "closes solid 'tetrahedron'"},
      {"wrongNormal.ascii.stl", "stated normal points against the winding"},
      {"missingFace.ascii.stl", "3 open edges"},
      {"singleFace.ascii.stl", "3 open edges"},
  };
  size_t seen = 0;
  for (const auto& entry : std::filesystem::directory_iterator(Model("broken"))) {
    const std::string name = entry.path().filename();
    ++seen;
    Result<PreparedMesh> p = LoadMesh(entry.path());
    if (auto e = errors.find(name); e != errors.end()) {
      ASSERT_FALSE(p) << name << " should be refused";
      EXPECT_TRUE(Contains(p.error().message(), e->second)) << p.error().message();
      EXPECT_TRUE(Contains(p.error().message(), name)) << p.error().message();
      continue;
    }
    ASSERT_TRUE(p) << name << ": " << p.error().message();
    if (auto w = warnings.find(name); w != warnings.end()) {
      bool found = false;
      for (const std::string& text : p->report.warnings) found |= Contains(text, w->second);
      EXPECT_TRUE(found) << name << " lacks the warning '" << w->second << "'";
    } else if (name == "wrongHeader.bin.stl") {
      EXPECT_EQ(p->report.stl.format, StlFormat::kBinary);  // starts with "solid", is binary
      EXPECT_TRUE(p->watertight());
    } else if (name == "wrongNormals.ascii.stl") {
      EXPECT_EQ(p->report.stl.normals_zero, 4u);  // zero normals: the winding is used
      EXPECT_TRUE(p->watertight());
    } else {
      ADD_FAILURE() << "no expectation for broken/" << name;
    }
  }
  EXPECT_EQ(seen, errors.size() + warnings.size() + 2);
}

TEST(SharedModels, RepairClosesTheMissingFaceButNotTheLoneSheet) {
  SKIP_WITHOUT_MODELS();
  MeshLoadOptions repair;
  repair.repair = true;
  Result<PreparedMesh> tetra = LoadMesh(Model("broken/missingFace.ascii.stl"), repair);
  ASSERT_TRUE(tetra);
  EXPECT_EQ(tetra->report.holes.filled.size(), 1u);
  EXPECT_TRUE(tetra->watertight());
  EXPECT_NEAR(tetra->shells.shells[0].volume_mm3, 1.0 / 6, 1e-12);
  Result<PreparedMesh> sheet = LoadMesh(Model("broken/singleFace.ascii.stl"), repair);
  ASSERT_TRUE(sheet);
  EXPECT_EQ(sheet->report.holes.left_open.size(), 1u);
  EXPECT_FALSE(sheet->watertight());
}

TEST(SharedModels, OddButLegalFilesLoad) {
  SKIP_WITHOUT_MODELS();
  Result<PreparedMesh> faceless = LoadMesh(Model("misc/faceless.ascii.stl"));
  ASSERT_TRUE(faceless);
  EXPECT_TRUE(faceless->mesh.facets.empty());
  Result<PreparedMesh> multi = LoadMesh(Model("misc/multiWordName.ascii.stl"));
  ASSERT_TRUE(multi);
  EXPECT_EQ(multi->report.stl.solid_names.at(0), "Model with a multi word name");
  Result<PreparedMesh> nameless = LoadMesh(Model("misc/namelessSolid.ascii.stl"));
  ASSERT_TRUE(nameless);
  EXPECT_TRUE(nameless->watertight());
  // This binary file was re-encoded as UTF-8 text: its size no longer matches its count.
  Result<PreparedMesh> mangled = LoadMesh(Model("misc/multiWordName.bin.stl"));
  ASSERT_FALSE(mangled);
  EXPECT_TRUE(Contains(mangled.error().message(), "declares 4 facets"));
}

}  // namespace
}  // namespace fdm::mesh
