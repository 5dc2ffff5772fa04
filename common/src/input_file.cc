#include "fdm/common/input_file.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <utility>

namespace fdm {
namespace {

// Buffers of this size and up come straight from the kernel, marked for huge pages.
constexpr size_t kMappedThreshold = size_t{1} << 20;

Status OpenError(const std::string& path, const char* what, int err) {
  return Status::NotFound(path + ": " + what + ": " + std::strerror(err));
}

Status TooLarge(const std::string& path, uint64_t max_bytes) {
  return Status::OutOfRange(path + ": input is larger than the limit of " +
                            DescribeByteCount(max_bytes) + " for this kind of file");
}

Status Changed(const std::string& path) {
  return Status::DataError(path +
                           ": the file changed while it was being read (another program is "
                           "writing it); read it again once it is complete");
}

int64_t MtimeNs(const struct stat& st) {
  return int64_t{st.st_mtim.tv_sec} * 1'000'000'000 + st.st_mtim.tv_nsec;
}

// Opens `path` for reading and stats it. Directories are refused here, since read() on one
// fails with a less helpful EISDIR later.
Result<int> OpenForReading(const std::string& path, struct stat& st) {
  int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return OpenError(path, "cannot open", errno);
  if (::fstat(fd, &st) != 0) {
    int err = errno;
    ::close(fd);
    return OpenError(path, "cannot stat", err);
  }
  if (S_ISDIR(st.st_mode)) {
    ::close(fd);
    return Status::NotFound(path + ": is a directory, not a file");
  }
  return fd;
}

// Reads until `len` bytes are in or the input ends; returns the count or -errno.
ssize_t ReadFully(int fd, char* p, size_t len) {
  size_t done = 0;
  while (done < len) {
    ssize_t n = ::read(fd, p + done, len - done);
    if (n == 0) break;
    if (n < 0) {
      if (errno == EINTR) continue;
      return -errno;
    }
    done += static_cast<size_t>(n);
  }
  return static_cast<ssize_t>(done);
}

bool Unchanged(int fd, const struct stat& before) {
  struct stat after {};
  if (::fstat(fd, &after) != 0) return false;
  return after.st_size == before.st_size && MtimeNs(after) == MtimeNs(before);
}

char* Allocate(size_t bytes) {
  if (bytes >= kMappedThreshold) {
    void* p = ::mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (p == MAP_FAILED) return nullptr;
    ::madvise(p, bytes, MADV_HUGEPAGE);
    return static_cast<char*>(p);
  }
  return new (std::nothrow) char[bytes == 0 ? 1 : bytes];
}

void Free(char* p, size_t bytes) {
  if (!p) return;
  if (bytes >= kMappedThreshold) {
    ::munmap(p, bytes);
  } else {
    delete[] p;
  }
}

}  // namespace

std::string DescribeByteCount(uint64_t bytes) {
  constexpr uint64_t kGiB = uint64_t{1} << 30, kMiB = uint64_t{1} << 20, kKiB = 1024;
  if (bytes >= kGiB && bytes % kGiB == 0) return std::to_string(bytes / kGiB) + " GiB";
  if (bytes >= kMiB && bytes % kMiB == 0) return std::to_string(bytes / kMiB) + " MiB";
  if (bytes >= kKiB && bytes % kKiB == 0) return std::to_string(bytes / kKiB) + " KiB";
  return std::to_string(bytes) + " bytes";
}

Result<InputFile> InputFile::Read(const std::string& path, uint64_t max_bytes) {
  struct stat st {};
  FDM_ASSIGN_OR_RETURN(int fd, OpenForReading(path, st));
  InputFile file;
  // A regular file is read at its stated size; one stating size 0 (such as those in /proc) may
  // still have content and is read as a stream.
  if (S_ISREG(st.st_mode) && st.st_size > 0) {
    const auto size = static_cast<uint64_t>(st.st_size);
    if (size > max_bytes) {
      ::close(fd);
      return TooLarge(path, max_bytes);
    }
    // One byte more than the size, so a file that grows while it is read is noticed.
    file.capacity_ = static_cast<size_t>(size) + 1;
    file.data_ = Allocate(file.capacity_);
    if (!file.data_) {
      ::close(fd);
      return Status::Unavailable(path + ": not enough memory to read " + std::to_string(size) +
                                 " bytes");
    }
    ssize_t n = ReadFully(fd, file.data_, file.capacity_);
    if (n < 0) {
      ::close(fd);
      return OpenError(path, "read failed", static_cast<int>(-n));
    }
    const bool same = static_cast<uint64_t>(n) == size && Unchanged(fd, st);
    ::close(fd);
    if (!same) return Changed(path);
    file.size_ = static_cast<size_t>(n);
    return file;
  }
  // A pipe or device: read in growing pieces until it ends or passes the limit.
  size_t capacity = size_t{1} << 16;
  for (;;) {
    char* grown = Allocate(capacity);
    if (!grown) {
      ::close(fd);
      return Status::Unavailable(path + ": not enough memory to read " + std::to_string(capacity) +
                                 " bytes");
    }
    if (file.data_) std::memcpy(grown, file.data_, file.size_);
    Free(file.data_, file.capacity_);
    file.data_ = grown;
    file.capacity_ = capacity;
    ssize_t n = ReadFully(fd, file.data_ + file.size_, capacity - file.size_);
    if (n < 0) {
      ::close(fd);
      return OpenError(path, "read failed", static_cast<int>(-n));
    }
    file.size_ += static_cast<size_t>(n);
    if (file.size_ < capacity) break;  // the input ended
    if (file.size_ >= max_bytes) {
      // At the limit: one more byte says whether the input goes on, without a buffer of twice
      // the limit.
      char probe;
      const ssize_t more = ReadFully(fd, &probe, 1);
      ::close(fd);
      if (more != 0) return TooLarge(path, max_bytes);
      return file;
    }
    capacity = static_cast<size_t>(std::min<uint64_t>(uint64_t{capacity} * 2, max_bytes));
  }
  ::close(fd);
  return file;
}

InputFile::InputFile(InputFile&& other) noexcept { *this = std::move(other); }

InputFile& InputFile::operator=(InputFile&& other) noexcept {
  if (this == &other) return *this;
  Release();
  data_ = std::exchange(other.data_, nullptr);
  size_ = std::exchange(other.size_, 0);
  capacity_ = std::exchange(other.capacity_, 0);
  return *this;
}

InputFile::~InputFile() { Release(); }

void InputFile::Release() {
  Free(data_, capacity_);
  data_ = nullptr;
  size_ = capacity_ = 0;
}

Result<InputStream> InputStream::Open(const std::string& path, uint64_t max_bytes) {
  struct stat st {};
  FDM_ASSIGN_OR_RETURN(int fd, OpenForReading(path, st));
  InputStream in;
  in.fd_ = fd;
  in.path_ = path;
  in.max_bytes_ = max_bytes;
  in.regular_ = S_ISREG(st.st_mode);
  in.size_at_open_ = st.st_size;
  in.mtime_ns_at_open_ = MtimeNs(st);
  if (in.regular_ && static_cast<uint64_t>(st.st_size) > max_bytes)
    return TooLarge(path, max_bytes);
  return in;
}

InputStream::InputStream(InputStream&& other) noexcept { *this = std::move(other); }

InputStream& InputStream::operator=(InputStream&& other) noexcept {
  if (this == &other) return *this;
  if (fd_ >= 0) ::close(fd_);
  fd_ = std::exchange(other.fd_, -1);
  path_ = std::move(other.path_);
  max_bytes_ = other.max_bytes_;
  offset_ = other.offset_;
  regular_ = other.regular_;
  size_at_open_ = other.size_at_open_;
  mtime_ns_at_open_ = other.mtime_ns_at_open_;
  return *this;
}

InputStream::~InputStream() {
  if (fd_ >= 0) ::close(fd_);
}

Result<size_t> InputStream::Read(std::span<char> buffer) {
  if (fd_ < 0) return Status::FailedPrecondition(path_ + ": the input is closed");
  if (buffer.empty()) return size_t{0};
  ssize_t n;
  do {
    n = ::read(fd_, buffer.data(), buffer.size());
  } while (n < 0 && errno == EINTR);
  if (n < 0) return OpenError(path_, "read failed", errno);
  offset_ += static_cast<uint64_t>(n);
  if (offset_ > max_bytes_) return TooLarge(path_, max_bytes_);
  if (regular_) {
    struct stat st {};
    const bool at_end = n == 0;
    // A regular file is checked at its end (and whenever it outgrows what it was at open).
    if (at_end || offset_ > static_cast<uint64_t>(size_at_open_)) {
      if (::fstat(fd_, &st) != 0 || st.st_size != size_at_open_ ||
          MtimeNs(st) != mtime_ns_at_open_ ||
          (at_end && offset_ != static_cast<uint64_t>(st.st_size))) {
        return Changed(path_);
      }
    }
  }
  return static_cast<size_t>(n);
}

}  // namespace fdm
