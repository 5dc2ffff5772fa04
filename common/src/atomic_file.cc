#include "fdm/common/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace fdm {
namespace {

Status Fail(const std::string& what, const std::string& path, int err) {
  return Status::IoError(path + ": " + what + ": " + std::strerror(err));
}

}  // namespace

Status WriteFileAtomically(const std::string& path, std::string_view contents) {
  std::string tmp = path + ".tmp." + std::to_string(::getpid());
  int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return Fail("cannot create", tmp, errno);
  const char* p = contents.data();
  size_t left = contents.size();
  while (left > 0) {
    ssize_t n = ::write(fd, p, left);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      int err = errno;
      ::close(fd);
      ::unlink(tmp.c_str());
      return Fail("write failed", tmp, err);
    }
    p += n;
    left -= static_cast<size_t>(n);
  }
  int flush_err = ::fsync(fd) == 0 ? 0 : errno;
  if (::close(fd) != 0 && flush_err == 0) flush_err = errno;
  if (flush_err != 0) {
    ::unlink(tmp.c_str());
    return Fail("cannot flush", tmp, flush_err);
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    int err = errno;
    ::unlink(tmp.c_str());
    return Fail("cannot rename into place", path, err);
  }
  return Status::Ok();
}

}  // namespace fdm
