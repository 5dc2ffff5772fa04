#include "fdm/mesh/stl_writer.h"

#include <filesystem>

#include <gtest/gtest.h>

#include "fdm/mesh/mesh_generators.h"
#include "fdm/mesh/mesh_loader.h"
#include "test_util.h"

namespace fdm::mesh {
namespace {

using testing::Signature;

// Round trip through a file: the same geometry, winding and topology come back.
void ExpectRoundTrip(const Mesh& m, StlFormat format) {
  std::string path =
      testing::UniqueTempPath(::testing::UnitTest::GetInstance()->current_test_info()->name());
  StlWriteOptions opts;
  opts.format = format;
  ASSERT_TRUE(WriteStlFile(path, m, opts).ok());
  Result<PreparedMesh> back = LoadMesh(path);
  ASSERT_TRUE(back) << back.error().message();
  EXPECT_EQ(back->report.stl.format, format);
  EXPECT_EQ(back->mesh.vertices.size(), m.vertices.size());
  EXPECT_EQ(Signature(back->mesh), Signature(m));
  EXPECT_TRUE(back->watertight());
  EXPECT_EQ(back->report.facets_flipped, 0u);
}

TEST(StlWriter, BinaryRoundTripsExactlyForFloatCoordinates) {
  ExpectRoundTrip(MakeBlock({-1, -2, 0}, {4, 0.5, 8}), StlFormat::kBinary);
  ExpectRoundTrip(MakeHollowBox({0, 0, 0}, {8, 8, 8}, 1), StlFormat::kBinary);
}

TEST(StlWriter, AsciiRoundTripsDoublesExactly) {
  ExpectRoundTrip(MakeSphere({0.1, 0.2, 0.3}, 7.3, 800), StlFormat::kAscii);
  ExpectRoundTrip(MakeTorus({0, 0, 0}, 10, 3, 24, 12), StlFormat::kAscii);
}

TEST(StlWriter, WritesInInches) {
  Mesh block = MakeBlock({0, 0, 0}, {25.4, 50.8, 12.7});
  StlWriteOptions opts;
  opts.format = StlFormat::kAscii;
  opts.units = LengthUnit::kInch;
  std::string text = StlBytes(block, opts);
  EXPECT_NE(text.find("vertex 1 2 0.5"), std::string::npos) << text.substr(0, 400);
}

TEST(StlWriter, LeavesNoTemporaryFileAndReportsUnwritablePaths) {
  std::string dir = testing::UniqueTempPath("stl_writer_dir");
  std::filesystem::create_directories(dir);
  ASSERT_TRUE(WriteStlFile(dir + "/a.stl", MakeBlock({0, 0, 0}, {1, 1, 1})).ok());
  size_t files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    ++files;
    EXPECT_EQ(e.path().filename(), "a.stl");
  }
  EXPECT_EQ(files, 1u);
  Status s = WriteStlFile("/nonexistent/dir/a.stl", MakeBlock({0, 0, 0}, {1, 1, 1}));
  EXPECT_EQ(s.code(), StatusCode::kIoError);
  EXPECT_NE(s.message().find("/nonexistent/dir/a.stl"), std::string::npos);
}

}  // namespace
}  // namespace fdm::mesh
