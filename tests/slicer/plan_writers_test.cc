#include "fdm/slicer/plan_writers.h"

#include <cstring>
#include <filesystem>
#include <set>
#include <sstream>

#include <gtest/gtest.h>

#include "slicer_test_util.h"

namespace fdm::slicer {
namespace {

using testing::Decompose;
using testing::kIn;
using testing::Plan;
using testing::Prepare;

BuildPlan TwoThicknessPlan() {
  mesh::Mesh m = mesh::MakeSphere({0, 0, 0.25 * kIn}, 0.25 * kIn, 4000);
  mesh::AppendMesh(m, mesh::MakeBlock({0.5 * kIn, -0.25 * kIn, 0}, {kIn, 0.25 * kIn, 0.5 * kIn}));
  static mesh::PreparedMesh p = Prepare(m);
  return Plan(p, Decompose(p), SlicingMethod::kLocal);
}

TEST(PlanWriters, SslHasOneRecordPerHeightAndThicknessInOrder) {
  BuildPlan plan = TwoThicknessPlan();
  std::istringstream in(SslText(plan, "test"));
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "Slice V0");
  std::getline(in, line);
  EXPECT_EQ(line, "FILE(test)");
  std::getline(in, line);
  EXPECT_EQ(line, "UNITS(INCH)");
  std::getline(in, line);
  EXPECT_EQ(line, "SLICES()");
  double last_z = -1, last_dz = -1;
  size_t records = 0, closes = 0, layers = 0, first_vertex_ok = 0;
  std::set<std::pair<long, long>> seen;
  bool ended = false;
  while (std::getline(in, line)) {
    if (line == "END") {
      ended = true;
      break;
    }
    if (line == "C") {
      ++closes;
      continue;
    }
    if (records == 1 && closes == 0 && line.rfind("Z ", 0) != 0) {
      // The first vertex, in inches, is the first layer's first contour point.
      double x, y;
      ASSERT_EQ(std::sscanf(line.c_str(), "%lf %lf", &x, &y), 2) << line;
      const Layer* first = nullptr;
      for (const Region& r : plan.regions) {
        for (const Layer& l : r.layers) {
          if (!first || l.tick < first->tick) first = &l;
        }
      }
      ASSERT_NE(first, nullptr);
      const Point2 p = first->contours[0].points[0];
      if (std::abs(x - p.x / kIn) < 1e-5 && std::abs(y - p.y / kIn) < 1e-5) ++first_vertex_ok;
    }
    if (line.rfind("Z ", 0) == 0) {
      double z, dz;
      ASSERT_EQ(std::sscanf(line.c_str(), "Z %lf %lf", &z, &dz), 2);
      EXPECT_TRUE(z > last_z || (z == last_z && dz > last_dz)) << line;
      EXPECT_TRUE(seen.insert({std::lround(z * 1e5), std::lround(dz * 1e5)}).second);
      last_z = z;
      last_dz = dz;
      ++records;
    }
  }
  EXPECT_TRUE(ended);
  EXPECT_GE(first_vertex_ok, 1u);
  size_t contours = 0;
  for (const Region& r : plan.regions) {
    layers += r.layers.size();
    for (const Layer& l : r.layers) contours += l.contours.size();
  }
  EXPECT_EQ(closes, contours);
  EXPECT_GT(records, plan.steps.size());  // some heights hold two thicknesses
  EXPECT_LE(records, layers);
}

TEST(PlanWriters, AsciiCliHeaderAndGeometry) {
  BuildPlan plan = TwoThicknessPlan();
  std::string cli = CliBytes(plan, CliEncoding::kAscii);
  EXPECT_EQ(cli.rfind("$$HEADERSTART\n$$ASCII\n$$UNITS/00000001.000000\n$$VERSION/200\n", 0), 0u);
  EXPECT_NE(cli.find("$$LAYERS/" + std::to_string(plan.steps.size()) + "\n"), std::string::npos);
  EXPECT_NE(cli.find("$$LABEL/1,"), std::string::npos);
  // One label per part and thickness.
  std::set<std::pair<uint32_t, long>> expected;
  for (const Region& r : plan.regions) expected.insert({r.part, std::lround(r.thickness_mm * 1e6)});
  size_t labels = 0;
  for (size_t at = 0; (at = cli.find("$$LABEL/", at)) != std::string::npos; ++at) ++labels;
  EXPECT_EQ(labels, expected.size());
  EXPECT_GE(labels, 2u);
  size_t layers = 0, polylines = 0;
  for (size_t at = 0; (at = cli.find("$$LAYER/", at)) != std::string::npos; ++at) ++layers;
  for (size_t at = 0; (at = cli.find("$$POLYLINE/", at)) != std::string::npos; ++at) ++polylines;
  size_t contours = 0;
  for (const Region& r : plan.regions) {
    for (const Layer& l : r.layers) contours += l.contours.size();
  }
  EXPECT_EQ(layers, plan.steps.size());
  EXPECT_EQ(polylines, contours);
  EXPECT_NE(cli.find("$$GEOMETRYEND"), std::string::npos);
}

TEST(PlanWriters, BinaryCliParsesBack) {
  BuildPlan plan = TwoThicknessPlan();
  std::string cli = CliBytes(plan, CliEncoding::kBinary);
  const std::string end = "$$HEADEREND";
  size_t at = cli.find(end);
  ASSERT_NE(at, std::string::npos);
  EXPECT_NE(cli.find("$$BINARY"), std::string::npos);
  at += end.size();
  size_t layers = 0, polylines = 0;
  float last_z = -1;
  while (at < cli.size()) {
    uint16_t cmd;
    std::memcpy(&cmd, cli.data() + at, 2);
    at += 2;
    if (cmd == 127) {
      float z;
      std::memcpy(&z, cli.data() + at, 4);
      at += 4;
      EXPECT_GT(z, last_z);
      ASSERT_LT(layers, plan.steps.size());
      EXPECT_FLOAT_EQ(z, static_cast<float>(plan.steps[layers].z_mm));
      last_z = z;
      ++layers;
    } else {
      ASSERT_EQ(cmd, 130);
      int32_t head[3];
      std::memcpy(head, cli.data() + at, 12);
      at += 12;
      EXPECT_GE(head[0], 1);
      EXPECT_TRUE(head[1] == 0 || head[1] == 1);
      ASSERT_GE(head[2], 4);
      at += static_cast<size_t>(head[2]) * 8;
      ++polylines;
    }
  }
  EXPECT_EQ(at, cli.size());
  EXPECT_EQ(layers, plan.steps.size());
  EXPECT_GT(polylines, layers);
}

TEST(PlanWriters, WritesAllFiles) {
  BuildPlan plan = TwoThicknessPlan();
  std::string dir = testing::UniqueTempPath("plan_out");
  std::filesystem::remove_all(dir);
  ASSERT_TRUE(WritePlanFiles(plan, dir, "local", 0.0, true).ok());
  for (const char* f : {"local.ssl", "local.cli", "local.bin.cli", "local.side.svg"}) {
    EXPECT_TRUE(std::filesystem::exists(dir + "/" + f)) << f;
  }
  size_t svgs = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir + "/local.layers")) {
    svgs += e.path().extension() == ".svg";
  }
  EXPECT_EQ(svgs, plan.steps.size());
  std::string side = SideViewSvg(plan, 0.0);
  EXPECT_NE(side.find("<rect"), std::string::npos);
  EXPECT_NE(side.find("0.0150 in"), std::string::npos);
  Status bad = WritePlanFiles(plan, "/proc/no/such/dir", "x", 0.0, false);
  EXPECT_FALSE(bad.ok());
}

}  // namespace
}  // namespace fdm::slicer
