// PtyDevice: the simulator's end of its serial line, a pseudo-terminal. Open() creates a pty
// (raw, no echo) and hands out its master; the slave is the machine's "serial port" that a host
// opens by its path, or by the symlink given at construction, which always points at the
// current pty. The device keeps a slave descriptor of its own open, so the master never reads
// EIO while no host has the line open. Unplug() plays a USB adapter pulled out: the symlink
// disappears and Open() refuses until the adapter is back, when a new pty appears behind the
// same symlink (the old one is gone with its master).
//
// Nothing is left behind: the destructor removes the symlink it made. A symlink already at
// that path (from a run that was killed) is replaced; any other file there is refused.
//
// Thread-safety: every member may be called from any thread.
#pragma once

#include <memory>
#include <string>

#include "fdm/common/result.h"
#include "fdm/common/thread_annotations.h"
#include "fdm/hwlink/wire.h"

namespace fdm::sim {

class PtyDevice {
 public:
  // `link`: a symlink to keep pointing at the pty, or empty for none. InvalidArgument when a
  // file other than a symlink is in the way, IoError when the first pty cannot be created.
  static Result<std::unique_ptr<PtyDevice>> Create(std::string link);
  ~PtyDevice();
  PtyDevice(const PtyDevice&) = delete;
  PtyDevice& operator=(const PtyDevice&) = delete;

  // The master of the current pty, for the caller to own and close: the first call returns the
  // pty Create made, later ones a new pty each (the previous slave is released). Unavailable
  // while unplugged, IoError when the system refuses a pty.
  Result<int> Open() EXCLUDES(mu_);
  // The adapter is pulled out until `back_at`: the symlink is removed now and made again by the
  // first Open() after `back_at`. The caller closes the master it holds.
  void Unplug(hwlink::TimePoint back_at) EXCLUDES(mu_);

  // The slave's path (/dev/pts/N) of the current pty, and the symlink's path (or "").
  std::string slave_path() const EXCLUDES(mu_);
  const std::string& link() const { return link_; }
  // The path a host should open: the symlink if there is one, else the slave.
  std::string host_path() const { return link_.empty() ? slave_path() : link_; }

 private:
  explicit PtyDevice(std::string link) : link_(std::move(link)) {}
  Status MakePty() REQUIRES(mu_);
  Status PointLink() REQUIRES(mu_);

  const std::string link_;
  mutable Mutex mu_;
  int master_ GUARDED_BY(mu_) = -1;  // made and not yet handed out
  int slave_ GUARDED_BY(mu_) = -1;   // held open so the master never sees EIO
  std::string slave_path_ GUARDED_BY(mu_);
  hwlink::TimePoint back_at_ GUARDED_BY(mu_){};
  bool unplugged_ GUARDED_BY(mu_) = false;
};

}  // namespace fdm::sim
