#include "fdm/common/input_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <fstream>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "../support/fails_with.h"
#include "temp_dir.h"

namespace fdm {
namespace {

using test_support::FailsWith;
using testing::TempDir;

void WriteFile(const std::string& path, const std::string& contents) {
  std::ofstream(path, std::ios::binary) << contents;
}

// A FIFO with a thread writing into it: `total` bytes, or without end until the reader goes.
class WrittenFifo {
 public:
  WrittenFifo(const std::string& path, uint64_t total) : path_(path) {
    std::signal(SIGPIPE, SIG_IGN);  // the writer sees EPIPE when the reader closes early
    EXPECT_EQ(::mkfifo(path.c_str(), 0600), 0);
    writer_ = std::thread([this, total] {
      int fd = ::open(path_.c_str(), O_WRONLY);
      if (fd < 0) return;
      std::string chunk(4096, 'x');
      uint64_t sent = 0;
      while (sent < total) {
        const size_t n = static_cast<size_t>(std::min<uint64_t>(chunk.size(), total - sent));
        ssize_t w = ::write(fd, chunk.data(), n);
        if (w <= 0) break;
        sent += static_cast<uint64_t>(w);
      }
      ::close(fd);
    });
  }
  ~WrittenFifo() { writer_.join(); }

 private:
  std::string path_;
  std::thread writer_;
};

constexpr uint64_t kEndless = ~uint64_t{0};

TEST(InputFile, ReadsARegularFileWhole) {
  TempDir dir;
  std::string contents(3 << 20, '\0');
  for (size_t i = 0; i < contents.size(); ++i) contents[i] = static_cast<char>(i * 7);
  WriteFile(dir.File("a.bin"), contents);
  Result<InputFile> f = InputFile::Read(dir.File("a.bin"), 4 << 20);
  ASSERT_TRUE(f) << f.error().message();
  EXPECT_EQ(f->bytes(), contents);
}

TEST(InputFile, ReadsAnEmptyFile) {
  TempDir dir;
  WriteFile(dir.File("empty"), "");
  Result<InputFile> f = InputFile::Read(dir.File("empty"), 100);
  ASSERT_TRUE(f) << f.error().message();
  EXPECT_TRUE(f->bytes().empty());
}

TEST(InputFile, ReadsAPipeToItsEnd) {
  TempDir dir;
  WrittenFifo fifo(dir.File("fifo"), 300'000);
  Result<InputFile> f = InputFile::Read(dir.File("fifo"), 1 << 20);
  ASSERT_TRUE(f) << f.error().message();
  EXPECT_EQ(f->bytes(), std::string(300'000, 'x'));
}

TEST(InputFile, StopsAnEndlessPipeAtTheLimit) {
  TempDir dir;
  WrittenFifo fifo(dir.File("fifo"), kEndless);
  Result<InputFile> f = InputFile::Read(dir.File("fifo"), 1 << 20);
  ASSERT_FALSE(f);
  EXPECT_TRUE(FailsWith(f.error(), StatusCode::kOutOfRange, "larger than the limit of 1 MiB"));
  EXPECT_EQ(f.error().message().rfind(dir.File("fifo"), 0), 0u) << f.error().message();
}

TEST(InputFile, APipeOfExactlyTheLimitIsRead) {
  TempDir dir;
  WrittenFifo fifo(dir.File("fifo"), 1 << 20);
  Result<InputFile> f = InputFile::Read(dir.File("fifo"), 1 << 20);
  ASSERT_TRUE(f) << f.error().message();
  EXPECT_EQ(f->bytes().size(), size_t{1} << 20);
}

TEST(InputFile, AFileStatingSizeZeroIsReadAsAStream) {
  // Files in /proc state size 0 and still have content.
  Result<InputFile> f = InputFile::Read("/proc/self/status", 1 << 20);
  ASSERT_TRUE(f) << f.error().message();
  EXPECT_NE(f->bytes().find("Name:"), std::string_view::npos);
}

TEST(InputFile, StopsDevZeroAtTheLimit) {
  Result<InputFile> f = InputFile::Read("/dev/zero", 3 << 20);
  ASSERT_FALSE(f);
  EXPECT_TRUE(FailsWith(f.error(), StatusCode::kOutOfRange,
                        "/dev/zero: input is larger than the limit of 3 MiB"));
}

TEST(InputFile, RefusesARegularFileOverTheLimitBeforeReadingIt) {
  TempDir dir;
  WriteFile(dir.File("big"), std::string(1001, 'a'));
  Result<InputFile> f = InputFile::Read(dir.File("big"), 1000);
  ASSERT_FALSE(f);
  EXPECT_TRUE(FailsWith(f.error(), StatusCode::kOutOfRange, "limit of 1000 bytes"));
  EXPECT_TRUE(InputFile::Read(dir.File("big"), 1001));
}

TEST(InputFile, ADirectoryIsNotFound) {
  TempDir dir;
  Result<InputFile> f = InputFile::Read(dir.path().string(), 1000);
  ASSERT_FALSE(f);
  EXPECT_TRUE(FailsWith(f.error(), StatusCode::kNotFound, "is a directory"));
}

TEST(InputFile, AMissingFileIsNotFound) {
  TempDir dir;
  Result<InputFile> f = InputFile::Read(dir.File("none.stl"), 1000);
  ASSERT_FALSE(f);
  EXPECT_TRUE(FailsWith(f.error(), StatusCode::kNotFound,
                        dir.File("none.stl") + ": cannot open: No such file"));
}

// Another thread moves the file's modification time on and on while it is read: every read
// either sees the file as it was throughout or is refused, and the refusals happen.
TEST(InputFile, AFileThatChangesWhileReadIsRefused) {
  TempDir dir;
  const std::string path = dir.File("moving");
  const std::string contents(16 << 20, 'm');
  WriteFile(path, contents);
  std::atomic<bool> stop{false};
  std::thread toucher([&] {
    int fd = ::open(path.c_str(), O_WRONLY);
    for (int64_t i = 1; fd >= 0 && !stop; ++i) {
      const struct timespec times[2] = {{0, UTIME_OMIT}, {1'000'000 + i, 0}};
      ::futimens(fd, times);
    }
    if (fd >= 0) ::close(fd);
  });
  int refused = 0;
  for (int attempt = 0; attempt < 50 && refused < 3; ++attempt) {
    Result<InputFile> f = InputFile::Read(path, 32 << 20);
    if (f) {
      EXPECT_EQ(f->bytes(), contents);
      continue;
    }
    EXPECT_TRUE(FailsWith(f.error(), StatusCode::kDataError, "changed while it was being read"));
    ++refused;
  }
  stop = true;
  toucher.join();
  EXPECT_GT(refused, 0);
}

Result<uint64_t> DrainStream(InputStream& in) {
  char buffer[65536];
  uint64_t total = 0;
  for (;;) {
    FDM_ASSIGN_OR_RETURN(size_t n, in.Read(buffer));
    if (n == 0) return total;
    total += n;
  }
}

TEST(InputStream, ReadsARegularFileInPieces) {
  TempDir dir;
  WriteFile(dir.File("a"), std::string(200'000, 'a'));
  Result<InputStream> in = InputStream::Open(dir.File("a"), 1 << 20);
  ASSERT_TRUE(in) << in.error().message();
  Result<uint64_t> total = DrainStream(*in);
  ASSERT_TRUE(total) << total.error().message();
  EXPECT_EQ(*total, 200'000u);
  EXPECT_EQ(in->offset(), 200'000u);
}

TEST(InputStream, StopsAnEndlessPipeAtTheLimit) {
  TempDir dir;
  WrittenFifo fifo(dir.File("fifo"), kEndless);
  Result<InputStream> in = InputStream::Open(dir.File("fifo"), 1 << 20);
  ASSERT_TRUE(in) << in.error().message();
  Result<uint64_t> total = DrainStream(*in);
  ASSERT_FALSE(total);
  EXPECT_TRUE(FailsWith(total.error(), StatusCode::kOutOfRange, "limit of 1 MiB"));
}

TEST(InputStream, StopsDevZeroAtTheLimit) {
  Result<InputStream> in = InputStream::Open("/dev/zero", 2 << 20);
  ASSERT_TRUE(in) << in.error().message();
  Result<uint64_t> total = DrainStream(*in);
  ASSERT_FALSE(total);
  EXPECT_TRUE(FailsWith(total.error(), StatusCode::kOutOfRange,
                        "/dev/zero: input is larger than the limit of 2 MiB"));
}

TEST(InputStream, RefusesARegularFileOverTheLimitAtOpen) {
  TempDir dir;
  WriteFile(dir.File("big"), std::string(5000, 'a'));
  Result<InputStream> in = InputStream::Open(dir.File("big"), 4096);
  ASSERT_FALSE(in);
  EXPECT_EQ(in.error().code(), StatusCode::kOutOfRange);
}

TEST(InputStream, AFileTruncatedWhileReadIsRefused) {
  TempDir dir;
  const std::string path = dir.File("shrinks");
  WriteFile(path, std::string(100'000, 's'));
  Result<InputStream> in = InputStream::Open(path, 1 << 20);
  ASSERT_TRUE(in) << in.error().message();
  char buffer[1000];
  ASSERT_TRUE(in->Read(buffer));
  ASSERT_EQ(::truncate(path.c_str(), 5000), 0);
  Result<uint64_t> rest = DrainStream(*in);
  ASSERT_FALSE(rest);
  EXPECT_TRUE(FailsWith(rest.error(), StatusCode::kDataError, "changed while it was being read"));
}

TEST(InputStream, AFileThatGrowsWhileReadIsRefused) {
  TempDir dir;
  const std::string path = dir.File("grows");
  WriteFile(path, std::string(10'000, 'g'));
  Result<InputStream> in = InputStream::Open(path, 1 << 20);
  ASSERT_TRUE(in) << in.error().message();
  std::ofstream(path, std::ios::binary | std::ios::app) << std::string(10'000, 'h');
  Result<uint64_t> total = DrainStream(*in);
  ASSERT_FALSE(total);
  EXPECT_EQ(total.error().code(), StatusCode::kDataError);
}

TEST(InputStream, ADirectoryOrMissingFileIsNotFound) {
  TempDir dir;
  EXPECT_EQ(InputStream::Open(dir.path().string(), 10).error().code(), StatusCode::kNotFound);
  EXPECT_EQ(InputStream::Open(dir.File("none"), 10).error().code(), StatusCode::kNotFound);
}

TEST(InputFile, DescribesByteCounts) {
  EXPECT_EQ(DescribeByteCount(uint64_t{4} << 30), "4 GiB");
  EXPECT_EQ(DescribeByteCount(64 << 20), "64 MiB");
  EXPECT_EQ(DescribeByteCount(2048), "2 KiB");
  EXPECT_EQ(DescribeByteCount(1000), "1000 bytes");
}

}  // namespace
}  // namespace fdm
