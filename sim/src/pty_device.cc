#include "fdm/sim/pty_device.h"

#include <fcntl.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <fmt/format.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <system_error>

namespace fdm::sim {

namespace fs = std::filesystem;

Result<std::unique_ptr<PtyDevice>> PtyDevice::Create(std::string link) {
  if (!link.empty()) {
    std::error_code ec;
    const fs::file_status st = fs::symlink_status(link, ec);
    if (fs::exists(st) && !fs::is_symlink(st)) {
      return Status::InvalidArgument(fmt::format(
          "--link {}: a file that is not a symlink is in the way; it is left alone", link));
    }
  }
  std::unique_ptr<PtyDevice> d(new PtyDevice(std::move(link)));
  MutexLock lock(d->mu_);
  FDM_RETURN_IF_ERROR(d->MakePty());
  return d;
}

PtyDevice::~PtyDevice() {
  MutexLock lock(mu_);
  if (master_ >= 0) ::close(master_);
  if (slave_ >= 0) ::close(slave_);
  if (!link_.empty()) {
    std::error_code ec;
    fs::remove(link_, ec);
    fs::remove(link_ + ".new", ec);
  }
}

Status PtyDevice::MakePty() {
  termios raw{};
  cfmakeraw(&raw);
  int master = -1, slave = -1;
  if (openpty(&master, &slave, nullptr, &raw, nullptr) != 0) {
    return Status::IoError(fmt::format("cannot create a pty: {}", std::strerror(errno)));
  }
  ::fcntl(master, F_SETFD, FD_CLOEXEC);
  ::fcntl(slave, F_SETFD, FD_CLOEXEC);
  char name[256];
  if (ttyname_r(slave, name, sizeof name) != 0) {
    const int e = errno;
    ::close(master);
    ::close(slave);
    return Status::IoError(fmt::format("cannot name the new pty: {}", std::strerror(e)));
  }
  if (master_ >= 0) ::close(master_);
  if (slave_ >= 0) ::close(slave_);
  master_ = master;
  slave_ = slave;
  slave_path_ = name;
  return PointLink();
}

Status PtyDevice::PointLink() {
  if (link_.empty()) return Status::Ok();
  // Repoint atomically, as udev does for /dev/serial/by-id: a host never sees the name missing.
  const std::string tmp = link_ + ".new";
  std::error_code ec;
  fs::remove(tmp, ec);
  fs::create_symlink(slave_path_, tmp, ec);
  if (!ec) fs::rename(tmp, link_, ec);
  if (ec) {
    fs::remove(tmp, ec);
    return Status::IoError(fmt::format("--link {}: {}", link_, ec.message()));
  }
  return Status::Ok();
}

Result<int> PtyDevice::Open() {
  MutexLock lock(mu_);
  if (unplugged_) {
    if (hwlink::Clock::now() < back_at_) {
      return Status::Unavailable(fmt::format("{}: unplugged", link_.empty() ? slave_path_ : link_));
    }
    unplugged_ = false;
  }
  if (master_ < 0) FDM_RETURN_IF_ERROR(MakePty());
  const int fd = master_;
  master_ = -1;
  return fd;
}

void PtyDevice::Unplug(hwlink::TimePoint back_at) {
  MutexLock lock(mu_);
  unplugged_ = true;
  back_at_ = back_at;
  if (slave_ >= 0) ::close(slave_);
  slave_ = -1;
  if (master_ >= 0) ::close(master_);
  master_ = -1;
  if (!link_.empty()) {
    std::error_code ec;
    fs::remove(link_, ec);
  }
}

std::string PtyDevice::slave_path() const {
  MutexLock lock(mu_);
  return slave_path_;
}

}  // namespace fdm::sim
