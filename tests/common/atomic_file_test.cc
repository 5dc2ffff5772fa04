#include "fdm/common/atomic_file.h"

#include <sys/resource.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "temp_dir.h"

namespace fdm {
namespace {

using testing::Contents;
using testing::Names;
using testing::TempDir;

// `dir` holds a.txt alone, and a.txt holds `contents`.
void ExpectOnlyATxt(const TempDir& dir, const std::string& contents) {
  EXPECT_EQ(Contents(dir.File("a.txt")), contents);
  EXPECT_EQ(Names(dir.path()), std::vector<std::string>{"a.txt"});
}

// Lowers the largest file this process may write (RLIMIT_FSIZE) for its lifetime, so writes
// past it fail with EFBIG as on a full disk; SIGXFSZ is ignored meanwhile.
class FileSizeLimit {
 public:
  explicit FileSizeLimit(rlim_t bytes) {
    ::getrlimit(RLIMIT_FSIZE, &saved_);
    previous_ = std::signal(SIGXFSZ, SIG_IGN);
    struct rlimit lowered = saved_;
    lowered.rlim_cur = bytes;
    ::setrlimit(RLIMIT_FSIZE, &lowered);
  }
  ~FileSizeLimit() {
    ::setrlimit(RLIMIT_FSIZE, &saved_);
    std::signal(SIGXFSZ, previous_);
  }

 private:
  struct rlimit saved_ {};
  void (*previous_)(int) = nullptr;
};

TEST(AtomicFile, WritesANewFile) {
  TempDir dir;
  ASSERT_TRUE(WriteFileAtomically(dir.File("a.txt"), "first").ok());
  ExpectOnlyATxt(dir, "first");
}

TEST(AtomicFile, ReplacesAnExistingFile) {
  TempDir dir;
  ASSERT_TRUE(WriteFileAtomically(dir.File("a.txt"), "a much longer first version").ok());
  ASSERT_TRUE(WriteFileAtomically(dir.File("a.txt"), "second").ok());
  ExpectOnlyATxt(dir, "second");
}

TEST(AtomicFile, AFailedWriteLeavesTheOldFileAndNoTemporary) {
  TempDir dir;
  ASSERT_TRUE(WriteFileAtomically(dir.File("a.txt"), "old").ok());
  Status st;
  {
    FileSizeLimit limit(4096);
    st = WriteFileAtomically(dir.File("a.txt"), std::string(100'000, 'n'));
  }
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.code(), StatusCode::kIoError);
  EXPECT_NE(st.message().find("write failed"), std::string::npos) << st.message();
  EXPECT_NE(st.message().find(dir.File("a.txt")), std::string::npos) << st.message();
  ExpectOnlyATxt(dir, "old");
}

TEST(AtomicFile, AFailedRenameLeavesNoTemporary) {
  TempDir dir;
  std::filesystem::create_directories(dir.path() / "taken" / "inside");
  Status st = WriteFileAtomically(dir.File("taken"), "x");
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.code(), StatusCode::kIoError);
  EXPECT_EQ(Names(dir.path()), std::vector<std::string>{"taken"});
}

TEST(AtomicFile, AMissingDirectoryIsAnIoErrorNamingThePath) {
  TempDir dir;
  Status st = WriteFileAtomically(dir.File("no/such/dir/a.txt"), "x");
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.code(), StatusCode::kIoError);
  EXPECT_NE(st.message().find(dir.File("no/such/dir/a.txt")), std::string::npos) << st.message();
}

}  // namespace
}  // namespace fdm
