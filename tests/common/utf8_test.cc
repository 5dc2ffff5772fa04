#include "fdm/common/utf8.h"

#include <gtest/gtest.h>

namespace fdm {
namespace {

std::string Valid(std::string_view text) {
  std::string out;
  AppendValidUtf8(out, text);
  return out;
}

constexpr const char* kReplacement = "\xEF\xBF\xBD";

TEST(Utf8, SkipsOnlyALeadingByteOrderMark) {
  EXPECT_EQ(SkipUtf8Bom("\xEF\xBB\xBFsolid x"), "solid x");
  EXPECT_EQ(SkipUtf8Bom("solid x"), "solid x");
  EXPECT_EQ(SkipUtf8Bom("\xEF\xBB"), "\xEF\xBB");
  EXPECT_EQ(SkipUtf8Bom(""), "");
  EXPECT_EQ(SkipUtf8Bom("a\xEF\xBB\xBF"), "a\xEF\xBB\xBF");
}

TEST(Utf8, AcceptsWellFormedText) {
  EXPECT_TRUE(IsValidUtf8(""));
  EXPECT_TRUE(IsValidUtf8("plain ASCII"));
  EXPECT_TRUE(IsValidUtf8("gr\xC3\xBC\xC3\x9F"));         // grüß
  EXPECT_TRUE(IsValidUtf8("\xE2\x82\xAC"));               // euro sign
  EXPECT_TRUE(IsValidUtf8("\xF0\x9F\x98\x80"));           // U+1F600
  EXPECT_TRUE(IsValidUtf8("\xF4\x8F\xBF\xBF"));           // U+10FFFF, the last code point
  EXPECT_TRUE(IsValidUtf8(std::string_view("a\0b", 3)));  // NUL is a character
}

TEST(Utf8, RefusesIllFormedText) {
  EXPECT_FALSE(IsValidUtf8("\xFC"));              // never a UTF-8 byte
  EXPECT_FALSE(IsValidUtf8("caf\xE9"));           // Latin-1
  EXPECT_FALSE(IsValidUtf8("\xC0\xAF"));          // overlong '/'
  EXPECT_FALSE(IsValidUtf8("\xE0\x80\xAF"));      // overlong, three bytes
  EXPECT_FALSE(IsValidUtf8("\xED\xA0\x80"));      // a surrogate, U+D800
  EXPECT_FALSE(IsValidUtf8("\xF4\x90\x80\x80"));  // past U+10FFFF
  EXPECT_FALSE(IsValidUtf8("\xE2\x82"));          // cut short
  EXPECT_FALSE(IsValidUtf8("\x80"));              // a lone continuation byte
}

TEST(Utf8, ReplacesEachMaximalInvalidSubpartOnce) {
  // The example of the Unicode standard (chapter 3, "U+FFFD substitution of maximal subparts").
  const std::string r = kReplacement;
  EXPECT_EQ(Valid("\x61\xF1\x80\x80\xE1\x80\xC2\x62\x80\x63\x80\xBF\x64"),
            "a" + r + r + r + "b" + r + "c" + r + r + "d");
  EXPECT_EQ(Valid("part\xFC.stl"), "part" + r + ".stl");
  EXPECT_EQ(Valid("\xED\xA0\x80"), r + r + r);  // a surrogate: each byte on its own
  EXPECT_EQ(Valid("gr\xC3\xBC\xC3\x9F"), "gr\xC3\xBC\xC3\x9F");
  EXPECT_TRUE(IsValidUtf8(Valid("\xFF\xFE\xC0\xAF\xF4\x90\x80\x80\xE2\x82")));
}

TEST(Utf8, AppendsToWhatIsThere) {
  std::string out = "name: ";
  AppendValidUtf8(out, "x\xFCy");
  EXPECT_EQ(out, std::string("name: x") + kReplacement + "y");
}

}  // namespace
}  // namespace fdm
