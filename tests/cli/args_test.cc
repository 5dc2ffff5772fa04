#include "args.h"

#include <gtest/gtest.h>

namespace fdm::cli {
namespace {

const std::vector<FlagSpec> kFlags = {
    {"out", true, "the file to write", "FILE", "", /*required=*/true},
    {"size", true, "overall size", "LENGTH", "20mm"},
    {"db", true, "the database", "FILE", "fdm-calib.sqlite", false, "FDM_TEST_DB"},
    {"place", true, "where a part goes", "XYZ"},
    {"json", false, "print JSON", ""},
};

EnvLookup Env(std::map<std::string, std::string> vars) {
  return [vars](const std::string& name) -> std::optional<std::string> {
    auto it = vars.find(name);
    if (it == vars.end() || it->second.empty()) return std::nullopt;
    return it->second;
  };
}

Result<Args> Parse(std::vector<std::string> argv, const EnvLookup& env = Env({})) {
  return Args::Parse(argv, kFlags, env);
}

TEST(Args, ParsesFlagsValuesAndPositionals) {
  Result<Args> a = Parse({"sphere", "--out", "a.stl", "--size=1in", "--json", "--", "--x"});
  ASSERT_TRUE(a) << a.error().message();
  EXPECT_EQ(a->positional(), (std::vector<std::string>{"sphere", "--x"}));
  EXPECT_EQ(*a->Get("out"), "a.stl");
  EXPECT_EQ(*a->Get("size"), "1in");
  EXPECT_TRUE(a->Has("json"));
  EXPECT_FALSE(a->Has("place"));
  EXPECT_FALSE(a->Get("place"));
}

TEST(Args, RepeatedFlagsKeepEveryValue) {
  Result<Args> a = Parse({"--out", "x", "--place", "1mm,2mm", "--place", "3mm,4mm"});
  ASSERT_TRUE(a);
  EXPECT_EQ(a->GetAll("place"), (std::vector<std::string>{"1mm,2mm", "3mm,4mm"}));
  EXPECT_EQ(*a->Get("place"), "3mm,4mm");
}

TEST(Args, MisuseNamesTheFlag) {
  EXPECT_EQ(Parse({"--out", "x", "--bogus"}).error().message(), "unknown option '--bogus'");
  EXPECT_EQ(Parse({"--out", "x", "-v"}).error().message(), "unknown option '-v'");
  EXPECT_EQ(Parse({"--out"}).error().message(), "option '--out' needs a value (FILE)");
  EXPECT_EQ(Parse({"--out", "x", "--json=yes"}).error().message(),
            "option '--json' takes no value");
  EXPECT_EQ(Parse({"--out", "x", "--bogus"}).error().code(), StatusCode::kInvalidArgument);
}

TEST(Args, ARequiredFlagMustBeGiven) {
  Result<Args> a = Parse({"sphere"});
  ASSERT_FALSE(a);
  EXPECT_EQ(a.error().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(a.error().message(), "option --out FILE is required");
}

TEST(Args, HelpNeedsNoRequiredFlag) {
  Result<Args> a = Parse({"--help"});
  ASSERT_TRUE(a) << a.error().message();
  EXPECT_TRUE(a->help());
}

TEST(Args, DefaultsStandInForAbsentFlags) {
  Result<Args> a = Parse({"--out", "x"});
  ASSERT_TRUE(a);
  EXPECT_EQ(*a->Get("size"), "20mm");
  EXPECT_FALSE(a->Has("size"));
  EXPECT_EQ(a->Source("size"), "the default of --size");
  EXPECT_EQ(a->Source("out"), "--out");
}

TEST(Args, TheEnvironmentStandsInBeforeTheDefault) {
  Result<Args> a = Parse({"--out", "x"}, Env({{"FDM_TEST_DB", "/data/calib.sqlite"}}));
  ASSERT_TRUE(a);
  EXPECT_EQ(*a->Get("db"), "/data/calib.sqlite");
  EXPECT_TRUE(a->Has("db"));
  EXPECT_EQ(a->Source("db"), "$FDM_TEST_DB");
  Result<Args> given =
      Parse({"--out", "x", "--db", "mine.sqlite"}, Env({{"FDM_TEST_DB", "/data/calib.sqlite"}}));
  ASSERT_TRUE(given);
  EXPECT_EQ(*given->Get("db"), "mine.sqlite");
  EXPECT_EQ(given->Source("db"), "--db");
  Result<Args> empty = Parse({"--out", "x"}, Env({{"FDM_TEST_DB", ""}}));
  ASSERT_TRUE(empty);
  EXPECT_EQ(*empty->Get("db"), "fdm-calib.sqlite");
}

TEST(Args, TheEnvironmentCanSupplyARequiredFlag) {
  const std::vector<FlagSpec> flags = {
      {"machine", true, "the machine", "NAME", "", true, "FDM_TEST_MACHINE"}};
  Result<Args> missing = Args::Parse({}, flags, Env({}));
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().message(),
            "option --machine NAME is required (or set the environment variable "
            "FDM_TEST_MACHINE)");
  Result<Args> a = Args::Parse({}, flags, Env({{"FDM_TEST_MACHINE", "p400"}}));
  ASSERT_TRUE(a) << a.error().message();
  EXPECT_EQ(*a->Get("machine"), "p400");
}

TEST(Args, HelpIsGeneratedFromTheTable) {
  EXPECT_EQ(FormatUsage("fdmctl generate SHAPE", kFlags),
            "Usage: fdmctl generate SHAPE --out FILE [OPTIONS]\n");
  const std::string help = FormatFlags(kFlags);
  EXPECT_NE(help.find("  --out FILE            the file to write (required)\n"), std::string::npos)
      << help;
  EXPECT_NE(help.find("  --size LENGTH         overall size (default 20mm)\n"), std::string::npos)
      << help;
  EXPECT_NE(help.find("the database (default fdm-calib.sqlite) (else $FDM_TEST_DB)"),
            std::string::npos)
      << help;
  EXPECT_NE(help.find("  --json                print JSON\n"), std::string::npos) << help;
  EXPECT_NE(help.find("  -h, --help            show this help\n"), std::string::npos) << help;
}

TEST(Args, ParseOrExitPrintsMisuseAndHelpAndElseFillsTheArgs) {
  Args args;
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(ParseOrExit("fdmctl test", {"--bogus"}, kFlags, "Help.\n", args), kExitUsage);
  const std::string error = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(error.rfind("fdmctl test: ", 0), 0u) << error;
  EXPECT_NE(error.find("--bogus"), std::string::npos) << error;
  ::testing::internal::CaptureStdout();
  EXPECT_EQ(ParseOrExit("fdmctl test", {"--help"}, kFlags, "Help.\n", args), kExitOk);
  EXPECT_EQ(::testing::internal::GetCapturedStdout(), "Help.\n" + FormatFlags(kFlags));
  EXPECT_EQ(ParseOrExit("fdmctl test", {"--out", "a.stl", "x"}, kFlags, "Help.\n", args),
            std::nullopt);
  EXPECT_EQ(args.Get("out"), "a.stl");
  EXPECT_EQ(args.positional(), (std::vector<std::string>{"x"}));
}

TEST(Args, ExitCodesFollowTheMeaningOfTheStatus) {
  EXPECT_EQ(ExitCodeFor(Status::Ok()), 0);
  EXPECT_EQ(ExitCodeFor(Status::InvalidArgument("--size")), 64);
  EXPECT_EQ(ExitCodeFor(Status::DataError("facet 3")), 65);
  EXPECT_EQ(ExitCodeFor(Status::OutOfRange("larger than the limit")), 65);
  EXPECT_EQ(ExitCodeFor(Status::NotFound("no such file")), 66);
  EXPECT_EQ(ExitCodeFor(Status::IoError("disk full")), 74);
  EXPECT_EQ(ExitCodeFor(Status::FailedPrecondition("busy")), 1);
  EXPECT_EQ(ExitCodeFor(Status::Unavailable("no memory")), 1);
  EXPECT_EQ(ExitCodeFor(Status::Internal("bug")), 1);
}

}  // namespace
}  // namespace fdm::cli
