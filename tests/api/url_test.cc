#include "fdm/api/url.h"

#include <gtest/gtest.h>

#include "../support/fails_with.h"
#include "fdm/api/request.h"
#include "fdm/api/safe_name.h"

namespace fdm::api {
namespace {

using test_support::FailsWith;

TEST(PercentDecode, DecodesEscapesOfEitherCaseAndKeepsTheRest) {
  EXPECT_EQ(*PercentDecode("a%20b%2fc%2F%41", DecodeMode::kPath), "a b/c/A");
  EXPECT_EQ(*PercentDecode("a+b", DecodeMode::kPath), "a+b");
  EXPECT_EQ(*PercentDecode("a+b", DecodeMode::kQuery), "a b");
  EXPECT_EQ(*PercentDecode("%00", DecodeMode::kPath), std::string(1, '\0'));
  EXPECT_EQ(*PercentDecode("..%2F..", DecodeMode::kPath), "../..");
}

TEST(PercentDecode, RefusesTruncatedOrNonHexEscapesNamingTheOffset) {
  EXPECT_TRUE(
      FailsWith(PercentDecode("abc%4", DecodeMode::kPath), StatusCode::kDataError, "offset 3"));
  EXPECT_TRUE(
      FailsWith(PercentDecode("%zz", DecodeMode::kPath), StatusCode::kDataError, "two hex digits"));
  EXPECT_TRUE(
      FailsWith(PercentDecode("%", DecodeMode::kQuery), StatusCode::kDataError, "offset 0"));
}

TEST(PercentEncode, RoundTripsEveryByte) {
  std::string all;
  for (int c = 0; c < 256; ++c) all.push_back(static_cast<char>(c));
  const std::string encoded = PercentEncode(all);
  EXPECT_EQ(encoded.find_first_not_of(
                "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-._~%"),
            std::string::npos);
  EXPECT_EQ(*PercentDecode(encoded, DecodeMode::kPath), all);
}

TEST(ParseQuery, KeepsOrderRepeatsAndEmptyValues) {
  Result<QueryParams> q = ParseQuery("state=done&name=a%20b+c&flag&&state=failed&empty=");
  ASSERT_TRUE(q.has_value()) << q.error().ToString();
  const QueryParams want = {
      {"state", "done"}, {"name", "a b c"}, {"flag", ""}, {"state", "failed"}, {"empty", ""}};
  EXPECT_EQ(*q, want);
  EXPECT_TRUE(ParseQuery("")->empty());
}

TEST(ParseQuery, NamesTheParameterWithABadEscape) {
  EXPECT_TRUE(
      FailsWith(ParseQuery("a=1&job=x%G1"), StatusCode::kDataError, "query parameter 'job'"));
}

TEST(ParseQuery, BoundsTheNumberOfParameters) {
  std::string query;
  for (size_t i = 0; i <= kMaxQueryParams; ++i) query += "k=v&";
  EXPECT_TRUE(FailsWith(ParseQuery(query), StatusCode::kOutOfRange, "more than 64 parameters"));
}

TEST(SplitTarget, SplitsAtTheFirstQuestionMark) {
  const TargetParts p = SplitTarget("/v1/jobs?x=1?2");
  EXPECT_EQ(p.path, "/v1/jobs");
  EXPECT_EQ(p.query, "x=1?2");
  EXPECT_EQ(SplitTarget("/v1").query, "");
}

TEST(IsSafeName, AcceptsOneHarmlessComponentOnly) {
  EXPECT_TRUE(IsSafeName("job-42.stl"));
  EXPECT_TRUE(IsSafeName("A_b.c-d"));
  for (const std::string_view bad :
       {"", ".", "..", "../etc", "a/b", ".hidden", "-rf", "a\\b", "a b", "caf\xc3\xa9"}) {
    EXPECT_FALSE(IsSafeName(bad)) << bad;
  }
  EXPECT_FALSE(IsSafeName(std::string("a\0b", 3)));
  EXPECT_TRUE(IsSafeName(std::string(kMaxSafeNameLength, 'a')));
  EXPECT_FALSE(IsSafeName(std::string(kMaxSafeNameLength + 1, 'a')));
}

TEST(ParseJsonBody, NamesLineColumnAndByteOfTheFault) {
  EXPECT_TRUE(FailsWith(ParseJsonBody("{\"a\": 1,}"), StatusCode::kDataError,
                        "malformed JSON at line 1, column 9 (byte 8)"));
  EXPECT_TRUE(
      FailsWith(ParseJsonBody("{\n  \"a\": tru\n}"), StatusCode::kDataError, "line 2, column"));
  EXPECT_TRUE(FailsWith(ParseJsonBody(""), StatusCode::kDataError, "body is empty"));
  EXPECT_EQ((*ParseJsonBody("{\"a\": [1, 2]}"))["a"][1], 2);
}

TEST(ParseJsonBody, RefusesDeepNesting) {
  const std::string deep =
      std::string(kMaxJsonDepth + 1, '[') + std::string(kMaxJsonDepth + 1, ']');
  EXPECT_TRUE(FailsWith(ParseJsonBody(deep), StatusCode::kDataError, "nesting deeper than 64"));
  const std::string ok = std::string(kMaxJsonDepth, '[') + std::string(kMaxJsonDepth, ']');
  EXPECT_TRUE(ParseJsonBody(ok).has_value());
}

TEST(Request, LooksUpHeadersWithoutCaseAndQueriesByFirstValue) {
  Request r;
  r.headers = {{"Content-Type", "application/json"}};
  r.query = {{"a", "1"}, {"a", "2"}};
  r.path_params = {{"id", "x"}};
  EXPECT_EQ(r.Header("content-type"), "application/json");
  EXPECT_FALSE(r.Header("accept").has_value());
  EXPECT_EQ(r.Query("a"), "1");
  EXPECT_FALSE(r.Query("b").has_value());
  EXPECT_EQ(r.Param("id"), "x");
  EXPECT_EQ(r.Param("other"), "");
}

}  // namespace
}  // namespace fdm::api
