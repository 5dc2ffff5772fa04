#include "fdm/calibdb/measurement_sheet.h"

#include <gtest/gtest.h>

namespace fdm::calibdb {
namespace {

TEST(MeasurementSheet, ReadsUnitsFromTheHeaderAndAByteOrderMark) {
  const std::string text =
      "\xef\xbb\xbf# a comment\n"
      "thickness_mm,flow_in3_per_s,width_in,z_mm,position,quality\n"
      "0.19,0.0001,0.020,5,\"north face, band 2\",curl\n"
      "0.0050,0.00006,0.016,,,\n";
  // The second row's thickness is in mm too: 0.005 mm is no layer.
  Result<std::vector<SheetRow>> bad = ParseMeasurementSheet(text, "s.csv");
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().code(), StatusCode::kDataError);
  EXPECT_NE(bad.error().message().find("s.csv: line 4: layer thickness 0.005mm"), std::string::npos)
      << bad.error().message();

  const std::string good =
      "\xef\xbb\xbfthickness_mm,flow_in3_per_s,width_in,z_mm,position,quality\n"
      "0.19,0.0001,0.020,5,\"north face, band 2\",curl\n";
  Result<std::vector<SheetRow>> rows = ParseMeasurementSheet(good, "s.csv");
  ASSERT_TRUE(rows) << rows.error().message();
  ASSERT_EQ(rows->size(), 1u);
  const Measurement& m = rows->front().measurement;
  EXPECT_EQ(rows->front().line, 2);
  EXPECT_DOUBLE_EQ(m.thickness.mm(), 0.19);
  EXPECT_NEAR(m.flow_mm3_per_s, 0.0001 * 16387.064, 1e-9);
  EXPECT_NEAR(m.width.in(), 0.020, 1e-15);
  ASSERT_TRUE(m.z);
  EXPECT_DOUBLE_EQ(m.z->mm(), 5.0);
  EXPECT_EQ(m.position, "north face, band 2");
  EXPECT_EQ(m.quality, "curl");
}

TEST(MeasurementSheet, EveryBadRowIsNamedByItsLineAndNothingIsReturned) {
  const std::string text =
      "thickness_in,flow_mm3_per_s,width_in\n"
      "0.005,1.0,0.016\n"
      "0.005,x,0.016\n"
      "0.0075,1.4,\n"
      "0.010,2.0\n";
  Result<std::vector<SheetRow>> rows = ParseMeasurementSheet(text, "s.csv");
  ASSERT_FALSE(rows);
  const std::string& e = rows.error().message();
  EXPECT_NE(e.find("s.csv: line 3: flow 'x' is not a number"), std::string::npos) << e;
  EXPECT_NE(e.find("s.csv: line 4: width is empty"), std::string::npos) << e;
  EXPECT_NE(e.find("s.csv: line 5: 2 fields, the header has 3"), std::string::npos) << e;
  EXPECT_NE(e.find("3 rows refused; nothing was added"), std::string::npos) << e;
}

TEST(MeasurementSheet, AColumnWithoutItsUnitIsRefused) {
  for (const char* header :
       {"thickness,flow_mm3_per_s,width_in", "thickness_in,flow,width_in",
        "thickness_in,flow_mm3_per_s,width_in,width_mm", "thickness_in,flow_mm3_per_s"}) {
    Result<std::vector<SheetRow>> rows =
        ParseMeasurementSheet(std::string(header) + "\n0.005,1,0.016\n", "s.csv");
    ASSERT_FALSE(rows) << header;
    EXPECT_NE(rows.error().message().find("s.csv: line 1:"), std::string::npos)
        << rows.error().message();
  }
}

// A blank sheet, filled in, reads back as the roads it lists.
TEST(MeasurementSheet, ABlankSheetFilledInReadsBack) {
  std::vector<PlannedRoad> roads;
  for (Length w : CalibrationRoadWidths()) {
    roads.push_back({Length::In(0.0075), w, 1.5, Length::In(0.27), 1});
  }
  for (LengthUnit unit : {LengthUnit::kInch, LengthUnit::kMillimetre}) {
    std::string sheet = FormatBlankSheet(roads, unit, "run 1");
    Result<std::vector<SheetRow>> blank = ParseMeasurementSheet(sheet, "blank.csv");
    ASSERT_FALSE(blank);  // the widths are empty
    std::string filled;
    for (size_t pos = 0; pos < sheet.size();) {
      size_t nl = sheet.find('\n', pos);
      std::string line = sheet.substr(pos, nl - pos);
      const size_t c1 = line.find(','), c2 = line.find(',', c1 + 1);
      if (line[0] != '#' && line.rfind("thickness", 0) != 0) {
        line.insert(c2 + 1, unit == LengthUnit::kInch ? "0.02" : "0.5");
      }
      filled += line + "\n";
      pos = nl + 1;
    }
    Result<std::vector<SheetRow>> rows = ParseMeasurementSheet(filled, "filled.csv");
    ASSERT_TRUE(rows) << rows.error().message() << "\n" << filled;
    ASSERT_EQ(rows->size(), 3u);
    for (const SheetRow& r : *rows) {
      EXPECT_NEAR(r.measurement.thickness.in(), 0.0075, 1e-6);
      EXPECT_NEAR(r.measurement.flow_mm3_per_s, 1.5, 1.5e-5);
      EXPECT_NE(r.measurement.position.find("band 2 road"), std::string::npos);
    }
  }
}

}  // namespace
}  // namespace fdm::calibdb
