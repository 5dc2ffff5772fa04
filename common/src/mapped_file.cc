#include "fdm/common/mapped_file.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace fdm {
namespace {

Status ErrnoStatus(const std::string& what, const std::string& path, int err) {
  std::string m = path + ": " + what + ": " + std::strerror(err);
  if (err == ENOENT) return Status::NotFound(std::move(m));
  return Status::IoError(std::move(m));
}

}  // namespace

Result<MappedFile> MappedFile::Open(const std::string& path) {
  int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return ErrnoStatus("cannot open", path, errno);
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    int err = errno;
    ::close(fd);
    return ErrnoStatus("cannot stat", path, err);
  }
  if (S_ISDIR(st.st_mode)) {
    ::close(fd);
    return Status::IoError(path + ": is a directory, not a file");
  }
  MappedFile file;
  if (S_ISREG(st.st_mode) && st.st_size > 0) {
    // MAP_POPULATE faults the whole file in at once: far cheaper than one fault per page.
    void* p = ::mmap(nullptr, static_cast<size_t>(st.st_size), PROT_READ,
                     MAP_PRIVATE | MAP_POPULATE, fd, 0);
    if (p != MAP_FAILED) {
      ::madvise(p, static_cast<size_t>(st.st_size), MADV_SEQUENTIAL);
      ::close(fd);
      file.map_ = p;
      file.map_size_ = static_cast<size_t>(st.st_size);
      file.bytes_ = std::string_view(static_cast<const char*>(p), file.map_size_);
      return file;
    }
  }
  // Not mappable (pipe, empty or special file): read it.
  char buf[1 << 16];
  for (;;) {
    ssize_t n = ::read(fd, buf, sizeof buf);
    if (n == 0) break;
    if (n < 0) {
      if (errno == EINTR) continue;
      int err = errno;
      ::close(fd);
      return ErrnoStatus("read failed", path, err);
    }
    file.copy_.append(buf, static_cast<size_t>(n));
  }
  ::close(fd);
  file.bytes_ = file.copy_;
  return file;
}

MappedFile::MappedFile(MappedFile&& other) noexcept { *this = std::move(other); }

MappedFile& MappedFile::operator=(MappedFile&& other) noexcept {
  if (this == &other) return *this;
  Release();
  map_ = other.map_;
  map_size_ = other.map_size_;
  copy_ = std::move(other.copy_);
  bytes_ = map_ ? other.bytes_ : std::string_view(copy_);
  other.map_ = nullptr;
  other.map_size_ = 0;
  other.bytes_ = {};
  return *this;
}

MappedFile::~MappedFile() { Release(); }

void MappedFile::Release() {
  if (map_) ::munmap(map_, map_size_);
  map_ = nullptr;
  map_size_ = 0;
}

}  // namespace fdm
