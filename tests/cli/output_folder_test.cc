#include "output_folder.h"

#include <filesystem>
#include <fstream>
#include <vector>

#include <gtest/gtest.h>

#include "fdm/common/atomic_file.h"
#include "temp_dir.h"

namespace fdm::cli {
namespace {

namespace fs = std::filesystem;
using fdm::testing::Contents;
using fdm::testing::Names;
using fdm::testing::TempDir;

// One run: writes `files` (name -> contents) into an output folder at `dest` and commits.
Status WriteRun(const std::string& dest,
                const std::vector<std::pair<std::string, std::string>>& files) {
  FDM_ASSIGN_OR_RETURN(OutputFolder out, OutputFolder::Begin(dest));
  for (const auto& [name, contents] : files) {
    FDM_RETURN_IF_ERROR(WriteFileAtomically(out.path() + "/" + name, contents));
  }
  return out.Commit();
}

TEST(OutputFolder, ARunCreatesTheFolderWithItsMarker) {
  TempDir dir;
  ASSERT_TRUE(WriteRun(dir.File("out"), {{"a.ssl", "A"}}).ok());
  EXPECT_EQ(Names(dir.File("out")), (std::vector<std::string>{kOutputMarker, "a.ssl"}));
  EXPECT_EQ(Names(dir.path()), std::vector<std::string>{"out"});
}

TEST(OutputFolder, CreatesMissingParentFolders) {
  TempDir dir;
  ASSERT_TRUE(WriteRun(dir.File("a/b/out/"), {{"x", "1"}}).ok());
  EXPECT_EQ(Contents(dir.path() / "a/b/out/x"), "1");
}

TEST(OutputFolder, ARerunLeavesNoStaleFileOfTheEarlierRun) {
  TempDir dir;
  ASSERT_TRUE(WriteRun(dir.File("out"), {{"uniform.ssl", "u"}, {"local.ssl", "old"}}).ok());
  ASSERT_TRUE(WriteRun(dir.File("out"), {{"local.ssl", "new"}}).ok());
  EXPECT_EQ(Names(dir.File("out")), (std::vector<std::string>{kOutputMarker, "local.ssl"}));
  EXPECT_EQ(Contents(dir.path() / "out/local.ssl"), "new");
  EXPECT_EQ(Names(dir.path()), std::vector<std::string>{"out"});
}

TEST(OutputFolder, AFailedRunLeavesTheEarlierOutputWholeAndNoTemporary) {
  TempDir dir;
  ASSERT_TRUE(WriteRun(dir.File("out"), {{"local.ssl", "old"}, {"local.cli", "old cli"}}).ok());
  {
    Result<OutputFolder> out = OutputFolder::Begin(dir.File("out"));
    ASSERT_TRUE(out) << out.error().message();
    ASSERT_TRUE(WriteFileAtomically(out->path() + "/local.ssl", "new").ok());
    // The run fails here (a write fails, the process is told to stop): no Commit().
  }
  EXPECT_EQ(Names(dir.File("out")),
            (std::vector<std::string>{kOutputMarker, "local.cli", "local.ssl"}));
  EXPECT_EQ(Contents(dir.path() / "out/local.ssl"), "old");
  EXPECT_EQ(Names(dir.path()), std::vector<std::string>{"out"});
}

TEST(OutputFolder, AnEmptyFolderMayBeReplaced) {
  TempDir dir;
  fs::create_directory(dir.path() / "out");
  ASSERT_TRUE(WriteRun(dir.File("out"), {{"x", "1"}}).ok());
  EXPECT_EQ(Contents(dir.path() / "out/x"), "1");
}

TEST(OutputFolder, AFolderThatNoRunWroteIsRefusedAndKept) {
  TempDir dir;
  fs::create_directory(dir.path() / "home");
  std::ofstream(dir.path() / "home/thesis.tex") << "years of work";
  Result<OutputFolder> out = OutputFolder::Begin(dir.File("home"));
  ASSERT_FALSE(out);
  EXPECT_EQ(out.error().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(out.error().message().find("holds files that no earlier run wrote"), std::string::npos)
      << out.error().message();
  EXPECT_EQ(Contents(dir.path() / "home/thesis.tex"), "years of work");
  EXPECT_EQ(Names(dir.path()), std::vector<std::string>{"home"});
}

// Puts a file part.stl ("solid") into `dir`, then begins an output folder at `dest` in `dir`.
Result<OutputFolder> BeginNextToPartStl(const TempDir& dir, const std::string& dest) {
  std::ofstream(dir.path() / "part.stl") << "solid";
  return OutputFolder::Begin(dir.File(dest));
}

TEST(OutputFolder, AFileIsRefused) {
  TempDir dir;
  Result<OutputFolder> out = BeginNextToPartStl(dir, "part.stl");
  ASSERT_FALSE(out);
  EXPECT_EQ(out.error().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(Contents(dir.path() / "part.stl"), "solid");
}

TEST(OutputFolder, AFolderBelowAFileIsAnIoError) {
  TempDir dir;
  Result<OutputFolder> out = BeginNextToPartStl(dir, "part.stl/out");
  ASSERT_FALSE(out);
  EXPECT_EQ(out.error().code(), StatusCode::kIoError);
}

TEST(OutputFolder, AbandonedTemporaryFoldersOfDeadRunsAreRemoved) {
  TempDir dir;
  // No process has pid 2^22 + 1 (above the kernel's pid_max limit).
  fs::create_directories(dir.path() / ".out.partial-4194305");
  ASSERT_TRUE(WriteRun(dir.File("out"), {{"x", "1"}}).ok());
  EXPECT_EQ(Names(dir.path()), std::vector<std::string>{"out"});
}

}  // namespace
}  // namespace fdm::cli
