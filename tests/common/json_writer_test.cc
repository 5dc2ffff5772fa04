#include "fdm/common/json_writer.h"

#include <cmath>

#include <gtest/gtest.h>

namespace fdm {
namespace {

TEST(JsonWriter, WritesNestedCompactDocuments) {
  JsonWriter w(false);
  w.BeginObject().Member("name", "a\"b\\c\n").Member("n", 3).Key("list").BeginArray();
  w.Number(1.5).Bool(true).Null().BeginObject().EndObject().EndArray().EndObject();
  EXPECT_EQ(w.str(), R"({"name":"a\"b\\c\n","n":3,"list":[1.5,true,null,{}]})");
}

TEST(JsonWriter, NonFiniteNumbersBecomeNull) {
  JsonWriter w(false);
  w.BeginArray().Number(NAN).Number(INFINITY).Number(-0.25).EndArray();
  EXPECT_EQ(w.str(), "[null,null,-0.25]");
}

TEST(JsonWriter, EscapesControlCharacters) {
  std::string out;
  AppendJsonString(out, std::string("\x01x", 2));
  EXPECT_EQ(out, "\"\\u0001x\"");
}

TEST(JsonWriter, PrettyPrintsWithIndent) {
  JsonWriter w;
  w.BeginObject().Member("a", 1).EndObject();
  EXPECT_EQ(w.str(), "{\n  \"a\": 1\n}");
}

}  // namespace
}  // namespace fdm
