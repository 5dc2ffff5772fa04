#include "fdm/common/units.h"

#include <gtest/gtest.h>

namespace fdm {
namespace {

TEST(Units, ParsesLengthsWithTheirUnit) {
  EXPECT_DOUBLE_EQ(ParseLength("0.030in")->mm(), 0.762);
  EXPECT_DOUBLE_EQ(ParseLength("0.76mm")->mm(), 0.76);
  EXPECT_DOUBLE_EQ(ParseLength(" 1e-3 in ")->in(), 1e-3);
  EXPECT_DOUBLE_EQ(ParseLength("+2mm")->mm(), 2.0);
}

TEST(Units, RefusesABareNumber) {
  Result<Length> r = ParseLength("0.030");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(r.error().message().find("has no unit"), std::string::npos) << r.error().message();
}

TEST(Units, RefusesUnknownUnitsAndNonNumbers) {
  EXPECT_FALSE(ParseLength("3ft"));
  EXPECT_FALSE(ParseLength("mm"));
  EXPECT_FALSE(ParseLength("nanmm"));
  EXPECT_FALSE(ParseLength("infin"));
  EXPECT_FALSE(ParseLengthUnit("km"));
  EXPECT_EQ(*ParseLengthUnit("in"), LengthUnit::kInch);
  EXPECT_EQ(*ParseLengthUnit("mm"), LengthUnit::kMillimetre);
}

TEST(Units, MetresAndCentimetresForScannedMeshes) {
  EXPECT_EQ(*ParseLengthUnit("m"), LengthUnit::kMetre);
  EXPECT_EQ(*ParseLengthUnit("cm"), LengthUnit::kCentimetre);
  EXPECT_DOUBLE_EQ(ParseLength("0.1m")->mm(), 100.0);
  EXPECT_DOUBLE_EQ(ParseLength("2.5cm")->mm(), 25.0);
  EXPECT_EQ(FormatLength(Length::Mm(1500), LengthUnit::kMetre, 3), "1.500m");
  EXPECT_EQ(FormatLength(Length::Mm(15), LengthUnit::kCentimetre, 1), "1.5cm");
}

TEST(Units, FormatsWithTheUnitWritten) {
  EXPECT_EQ(FormatLength(Length::In(0.03), LengthUnit::kInch), "0.0300in");
  EXPECT_EQ(FormatLength(Length::In(1), LengthUnit::kMillimetre, 2), "25.40mm");
}

}  // namespace
}  // namespace fdm
