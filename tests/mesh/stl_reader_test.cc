#include "fdm/mesh/stl_reader.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>

#include <gtest/gtest.h>

#include "../support/fails_with.h"
#include "fdm/mesh/mesh_generators.h"
#include "fdm/mesh/stl_writer.h"
#include "test_util.h"

namespace fdm::mesh {
namespace {

using fdm::test_support::FailsWith;

constexpr const char* kTetra =
    "solid tetra\n"
    "facet normal 0 0 -1\n outer loop\n  vertex 0 0 0\n  vertex 0 1 0\n  vertex 1 0 0\n"
    " endloop\nendfacet\n"
    "facet normal 0 -1 0\n outer loop\n  vertex 0 0 0\n  vertex 1 0 0\n  vertex 0 0 1\n"
    " endloop\nendfacet\n"
    "facet normal -1 0 0\n outer loop\n  vertex 0 0 0\n  vertex 0 0 1\n  vertex 0 1 0\n"
    " endloop\nendfacet\n"
    "facet normal 0.577 0.577 0.577\n outer loop\n  vertex 1 0 0\n  vertex 0 1 0\n"
    "  vertex 0 0 1\n endloop\nendfacet\n"
    "endsolid tetra\n";

std::string Replace(std::string s, const std::string& from, const std::string& to) {
  size_t at = s.find(from);
  if (at != std::string::npos) s.replace(at, from.size(), to);
  return s;
}

std::string ErrorOf(std::string_view bytes) {
  Result<StlFile> r = ReadStlBytes(bytes, "part.stl");
  EXPECT_FALSE(r) << "expected an error";
  if (r) return "";
  EXPECT_EQ(r.error().code(), StatusCode::kDataError);
  return r.error().message();
}

#define EXPECT_CONTAINS(haystack, needle) \
  EXPECT_NE(std::string(haystack).find(needle), std::string::npos) << (haystack)

TEST(StlReader, ReadsAscii) {
  Result<StlFile> r = ReadStlBytes(kTetra, "t.stl");
  ASSERT_TRUE(r) << r.error().message();
  EXPECT_EQ(r->info.format, StlFormat::kAscii);
  EXPECT_EQ(r->soup.facet_count(), 4u);
  ASSERT_EQ(r->info.solid_names.size(), 1u);
  EXPECT_EQ(r->info.solid_names[0], "tetra");
  EXPECT_EQ(r->info.normals_disagreeing, 0u);
  EXPECT_TRUE(r->info.warnings.empty());
  EXPECT_EQ(r->soup.corners[2], (Vec3{1, 0, 0}));
}

TEST(StlReader, AsciiAndBinaryOfOneMeshGiveTheSameSoup) {
  Mesh sphere = MakeSphere({0, 0, 0}, 8, 500);
  StlWriteOptions ascii{StlFormat::kAscii};
  Result<StlFile> a = ReadStlBytes(StlBytes(sphere, ascii), "a.stl");
  Result<StlFile> b = ReadStlBytes(StlBytes(sphere), "b.stl");
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->info.format, StlFormat::kAscii);
  EXPECT_EQ(b->info.format, StlFormat::kBinary);
  ASSERT_EQ(a->soup.corners.size(), b->soup.corners.size());
  for (size_t i = 0; i < a->soup.corners.size(); ++i) {
    Vec3 d = a->soup.corners[i] - b->soup.corners[i];
    ASSERT_LT(Norm(d), 1e-5) << i;  // binary stores float32
  }
}

TEST(StlReader, BinaryWhoseHeaderStartsWithSolidIsBinary) {
  Mesh block = MakeBlock({0, 0, 0}, {1, 2, 3});
  StlWriteOptions opts;
  opts.solid_name = "solid block exported by a tool that writes this";
  Result<StlFile> r = ReadStlBytes(StlBytes(block, opts), "b.stl");
  ASSERT_TRUE(r) << r.error().message();
  EXPECT_EQ(r->info.format, StlFormat::kBinary);
  EXPECT_EQ(r->soup.facet_count(), 12u);
}

TEST(StlReader, ReadsSeveralSolidsCrlfUpperCaseAndScientificNotation) {
  std::string second = Replace(Replace(kTetra, "tetra", "second"), "tetra", "second");
  second = Replace(second, "vertex 1 0 0", "VERTEX 1.0E+00 +0e0 -0.0");
  second = Replace(second, "facet normal", "FACET NORMAL");
  std::string text = std::string(kTetra) + second;
  std::string crlf;
  for (char c : text) {
    if (c == '\n') crlf += '\r';
    crlf += c;
  }
  Result<StlFile> r = ReadStlBytes(crlf, "two.stl");
  ASSERT_TRUE(r) << r.error().message();
  EXPECT_EQ(r->soup.facet_count(), 8u);
  ASSERT_EQ(r->info.solid_names.size(), 2u);
  EXPECT_EQ(r->info.solid_names[1], "second");
  EXPECT_EQ(r->soup.corners[14], (Vec3{1, 0, 0}));
}

TEST(StlReader, ConvertsInchesToMillimetres) {
  StlReadOptions opts;
  opts.units = LengthUnit::kInch;
  Result<StlFile> r = ReadStlBytes(kTetra, "t.stl", opts);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->info.units, LengthUnit::kInch);
  EXPECT_DOUBLE_EQ(r->soup.corners[2].x, 25.4);
}

TEST(StlReader, EmptyFile) { EXPECT_CONTAINS(ErrorOf(""), "part.stl: file is empty"); }

TEST(StlReader, WhiteSpaceOnly) { EXPECT_CONTAINS(ErrorOf(" \n\t "), "not an STL file"); }

TEST(StlReader, ASolidWithNothingInIt) {
  Result<StlFile> r = ReadStlBytes("solid", "part.stl");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->soup.facet_count(), 0u);
  EXPECT_EQ(r->info.warnings.size(), 1u);
}

TEST(StlReader, TooShortForBinaryAndNotText) {
  EXPECT_CONTAINS(ErrorOf("hello world"), "too short for a binary STL");
}

TEST(StlReader, TruncatedBinaryNamesCountsAndSize) {
  std::string bytes = StlBytes(MakeBlock({0, 0, 0}, {1, 1, 1}));
  bytes.resize(bytes.size() - 20);
  std::string m = ErrorOf(bytes);
  EXPECT_CONTAINS(m, "declares 12 facets");
  EXPECT_CONTAINS(m, "room for 11 whole facets");
  EXPECT_CONTAINS(m, "truncated");
}

TEST(StlReader, CountThatDisagreesWithTheSize) {
  std::string bytes = StlBytes(MakeBlock({0, 0, 0}, {1, 1, 1}));
  uint32_t wrong = 1000;
  std::memcpy(bytes.data() + 80, &wrong, 4);
  EXPECT_CONTAINS(ErrorOf(bytes), "declares 1000 facets");
}

TEST(StlReader, NonFiniteBinaryCoordinate) {
  std::string bytes = StlBytes(MakeBlock({0, 0, 0}, {1, 1, 1}));
  float nan = NAN;
  std::memcpy(bytes.data() + 84 + 50 * 3 + 12 + 4, &nan, 4);
  std::string m = ErrorOf(bytes);
  EXPECT_CONTAINS(m, "facet 4 (byte 234)");
  EXPECT_CONTAINS(m, "not a finite number");
}

TEST(StlReader, NonFiniteAsciiCoordinate) {
  EXPECT_CONTAINS(ErrorOf(Replace(kTetra, "vertex 0 1 0", "vertex 0 inf 0")),
                  "part.stl:5: vertex coordinate is not a finite number");
}

TEST(StlReader, UnparseableNumberNamesTheLine) {
  std::string m = ErrorOf(Replace(kTetra, "vertex 0 0 1\n endloop\nendfacet\nfacet normal -1",
                                  "vertex 0 0 1x\n endloop\nendfacet\nfacet normal -1"));
  EXPECT_CONTAINS(m, "part.stl:13: expected a number for a vertex coordinate, found '1x'");
}

TEST(StlReader, MissingEndloop) {
  std::string m = ErrorOf(Replace(kTetra, "vertex 1 0 0\n endloop\n", "vertex 1 0 0\n"));
  EXPECT_CONTAINS(m, "part.stl:7: expected 'endloop' after the third vertex, found 'endfacet'");
}

TEST(StlReader, MissingEndfacet) {
  std::string m = ErrorOf(
      Replace(kTetra, "endloop\nendfacet\nfacet normal 0 -1 0", "endloop\nfacet normal 0 -1 0"));
  EXPECT_CONTAINS(m, "expected 'endfacet' after 'endloop', found 'facet'");
}

TEST(StlReader, FacetsWithOtherThanThreeVertices) {
  EXPECT_CONTAINS(ErrorOf(Replace(kTetra, "  vertex 1 0 0\n endloop", " endloop")),
                  "part.stl:2: facet 1 has 2 vertices; STL facets have exactly 3");
  EXPECT_CONTAINS(ErrorOf(Replace(kTetra, "  vertex 1 0 0\n endloop",
                                  "  vertex 1 0 0\n  vertex 1 1 1\n endloop")),
                  "facet 1 has 4 vertices");
}

TEST(StlReader, MissingNormalNumbers) {
  EXPECT_CONTAINS(ErrorOf(Replace(kTetra, "facet normal 0 0 -1", "facet normal")),
                  "part.stl:3: expected a number for the facet normal, found 'outer'");
}

TEST(StlReader, GarbageAfterSolidLine) {
  EXPECT_CONTAINS(ErrorOf("solid x\nbanana\n"), "expected 'facet' or 'endsolid', found 'banana'");
}

TEST(StlReader, ToleratesAMissingEndsolidWithAWarning) {
  Result<StlFile> r = ReadStlBytes(Replace(kTetra, "endsolid tetra\n", ""), "t.stl");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->soup.facet_count(), 4u);
  ASSERT_EQ(r->info.warnings.size(), 1u);
  EXPECT_CONTAINS(r->info.warnings[0], "without 'endsolid'");
}

TEST(StlReader, WarnsWhenEndsolidNamesAnotherSolid) {
  Result<StlFile> r = ReadStlBytes(Replace(kTetra, "endsolid tetra", "endsolid other"), "t.stl");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->info.warnings.size(), 1u);
  EXPECT_CONTAINS(r->info.warnings[0], "'endsolid other' closes solid 'tetra'");
}

TEST(StlReader, CountsNormalsThatDisagreeWithTheWinding) {
  Result<StlFile> r =
      ReadStlBytes(Replace(kTetra, "facet normal 0 0 -1", "facet normal 0 0 1"), "t.stl");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->info.normals_disagreeing, 1u);
  EXPECT_CONTAINS(r->info.warnings.at(0), "t.stl:2: facet 1: stated normal points against");
}

TEST(StlReader, IgnoresNotANumberNormalsWithAWarning) {
  Result<StlFile> r =
      ReadStlBytes(Replace(kTetra, "facet normal 0 -1 0", "facet normal NaN nan NAN"), "t.stl");
  ASSERT_TRUE(r) << r.error().message();
  EXPECT_EQ(r->info.normals_invalid, 1u);
  EXPECT_EQ(r->soup.facet_count(), 4u);
}

TEST(StlReader, ZeroNormalsAreCountedNotWarned) {
  Result<StlFile> r =
      ReadStlBytes(Replace(kTetra, "facet normal 0 0 -1", "facet normal 0 0 0"), "t.stl");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->info.normals_zero, 1u);
  EXPECT_TRUE(r->info.warnings.empty());
}

TEST(StlReader, CapsRepeatedWarningsButCountsThemAll) {
  Mesh sphere = MakeSphere({0, 0, 0}, 8, 500);
  std::string text = "solid s\n";
  char line[200];
  for (uint32_t f = 0; f < sphere.facets.size(); ++f) {
    Vec3 n = -FacetNormal(sphere, f);  // every stated normal points inward
    std::snprintf(line, sizeof line, "facet normal %.6f %.6f %.6f\nouter loop\n", n.x, n.y, n.z);
    text += line;
    for (int k = 0; k < 3; ++k) {
      Vec3 p = sphere.corner(f, k);
      std::snprintf(line, sizeof line, "vertex %.17g %.17g %.17g\n", p.x, p.y, p.z);
      text += line;
    }
    text += "endloop\nendfacet\n";
  }
  text += "endsolid s\n";
  Result<StlFile> r = ReadStlBytes(text, "s.stl");
  ASSERT_TRUE(r) << r.error().message();
  EXPECT_EQ(r->info.normals_disagreeing, sphere.facets.size());
  EXPECT_EQ(r->info.warnings.size(), 5u);
}

TEST(StlReader, MissingFileIsNotFound) {
  Result<StlFile> r = ReadStlFile("/nonexistent/part.stl");
  EXPECT_TRUE(FailsWith(r, StatusCode::kNotFound, "/nonexistent/part.stl"));
}

TEST(StlReader, ADirectoryIsNotFound) {
  Result<StlFile> r = ReadStlFile("/");
  EXPECT_TRUE(FailsWith(r, StatusCode::kNotFound, "/: is a directory"));
}

TEST(StlReader, ReadsFilesFromDisk) {
  std::string path = testing::UniqueTempPath("reader_disk.stl");
  { std::ofstream(path) << kTetra; }
  Result<StlFile> r = ReadStlFile(path);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->soup.facet_count(), 4u);
  EXPECT_EQ(r->info.file_bytes, std::strlen(kTetra));
}

TEST(StlReader, AnEndlessDeviceIsRefusedAfterItsHeader) {
  Result<StlFile> r = ReadStlFile("/dev/zero");
  EXPECT_TRUE(
      FailsWith(r, StatusCode::kDataError, "/dev/zero: binary STL header declares 0 facets"));
}

TEST(StlReader, AsciiAfterAByteOrderMarkIsAscii) {
  Result<StlFile> r = ReadStlBytes(std::string("\xEF\xBB\xBF") + kTetra, "bom.stl");
  ASSERT_TRUE(r) << r.error().message();
  EXPECT_EQ(r->info.format, StlFormat::kAscii);
  EXPECT_EQ(r->soup.facet_count(), 4u);
  ASSERT_EQ(r->info.solid_names.size(), 1u);
  EXPECT_EQ(r->info.solid_names[0], "tetra");
}

TEST(StlReader, AByteOrderMarkKeepsLineNumbers) {
  std::string m = ErrorOf(std::string("\xEF\xBB\xBF") + Replace(kTetra, "0.577 0.577", "x y"));
  EXPECT_CONTAINS(m, "part.stl:23: expected a number for the facet normal, found 'x'");
}

TEST(StlReader, AsciiEndingInControlZIsAccepted) {
  for (std::string end : {"\x1A", "\r\n\x1A", "\x1A\x1A", "\x1A\n"}) {
    Result<StlFile> r = ReadStlBytes(kTetra + end, "dos.stl");
    ASSERT_TRUE(r) << r.error().message();
    EXPECT_EQ(r->info.format, StlFormat::kAscii);
    EXPECT_EQ(r->soup.facet_count(), 4u);
    EXPECT_TRUE(r->info.warnings.empty());
  }
}

TEST(StlReader, ControlZInsideTheTextIsStillAnError) {
  std::string text = Replace(kTetra, "endloop\nendfacet\nfacet normal -1",
                             "endloop\nendfacet\n\x1A"
                             "facet normal -1");
  EXPECT_FALSE(ReadStlBytes(text, "part.stl"));
}

class StlFileOnDisk : public ::testing::Test {
 protected:
  void TearDown() override { std::remove(path_.c_str()); }
  const std::string& Write(const std::string& bytes) {
    std::ofstream(path_, std::ios::binary) << bytes;
    return path_;
  }
  std::string path_ = testing::UniqueTempPath("reader_on_disk.stl");
};

// Large files take the reader's streaming path; they read as the same bytes in memory do.
TEST_F(StlFileOnDisk, LargeFilesReadAsTheirBytesDo) {
  Mesh sphere = MakeSphere({0, 0, 0}, 8, 60'000);
  std::string ascii = "\xEF\xBB\xBF" + StlBytes(sphere, {StlFormat::kAscii}) + "\x1A";
  for (const std::string& bytes : {StlBytes(sphere), ascii}) {
    Result<StlFile> from_disk = ReadStlFile(Write(bytes));
    Result<StlFile> from_memory = ReadStlBytes(bytes, path_);
    ASSERT_TRUE(from_disk) << from_disk.error().message();
    ASSERT_TRUE(from_memory) << from_memory.error().message();
    EXPECT_EQ(from_disk->info.format, from_memory->info.format);
    EXPECT_EQ(from_disk->info.file_bytes, bytes.size());
    EXPECT_EQ(from_disk->soup.corners, from_memory->soup.corners);
  }
}

TEST_F(StlFileOnDisk, NonFiniteCoordinateFarIntoALargeFileNamesItsFacet) {
  std::string bytes = StlBytes(MakeSphere({0, 0, 0}, 8, 60'000));
  float inf = INFINITY;
  std::memcpy(bytes.data() + 84 + 50 * 45'000 + 24, &inf, 4);
  Result<StlFile> r = ReadStlFile(Write(bytes));
  EXPECT_TRUE(FailsWith(r, StatusCode::kDataError, "facet 45001 (byte 2250084)"));
}

TEST_F(StlFileOnDisk, LargeFileWhoseCountDisagreesWithItsSize) {
  std::string bytes = StlBytes(MakeSphere({0, 0, 0}, 8, 60'000));
  bytes += "trailing";
  Result<StlFile> r = ReadStlFile(Write(bytes));
  EXPECT_TRUE(
      FailsWith(r, StatusCode::kDataError, "but the file has " + std::to_string(bytes.size())));
}

}  // namespace
}  // namespace fdm::mesh
