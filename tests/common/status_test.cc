#include "fdm/common/status.h"

#include <gtest/gtest.h>

#include "fdm/common/result.h"

namespace fdm {
namespace {

TEST(Status, CarriesContext) {
  Status s = Status::DataError("bad facet").WithContext("part.stl");
  EXPECT_EQ(s.message(), "part.stl: bad facet");
  EXPECT_EQ(s.ToString(), "data error: part.stl: bad facet");
  EXPECT_TRUE(Status::Ok().WithContext("x").ok());
}

Result<int> Half(int n) {
  if (n % 2 != 0) return Status::InvalidArgument(std::to_string(n) + " is odd");
  return n / 2;
}

Result<int> Quarter(int n) {
  FDM_ASSIGN_OR_RETURN(int half, Half(n));
  FDM_ASSIGN_OR_RETURN(half, Half(half));
  return half;
}

Status CheckEven(int n) {
  FDM_RETURN_IF_ERROR(Half(n));
  return Status::Ok();
}

TEST(Status, AssignOrReturnPassesTheFirstFailureOn) {
  EXPECT_EQ(*Quarter(8), 2);
  Result<int> r = Quarter(6);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(r.error().message(), "3 is odd");
  EXPECT_TRUE(CheckEven(4).ok());
  EXPECT_EQ(CheckEven(5).message(), "5 is odd");
}

}  // namespace
}  // namespace fdm
