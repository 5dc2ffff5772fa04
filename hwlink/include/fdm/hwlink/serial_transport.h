// SerialTransport: carries a LinkEndpoint (host or machine session) over a serial device with
// Boost.Asio, on its own I/O thread. The port is opened exclusively (TIOCEXCL), in raw mode,
// 8N1 without flow control, at any baud rate (termios2), with stale input flushed. Reads feed
// OnBytes, a timer armed at NextDeadline() calls OnTimer, and writes drain TakeOutbox one frame
// at a time. When the device vanishes (a USB adapter unplugged, a pty closed) the endpoint is
// told, and the device is reopened with exponential back-off until it returns.
//
// Thread-safety: Post(), status() and Stop() may be called from any thread, Stop() from several
// at once, except from the I/O thread's own callbacks (Stop from there would wait for itself). The
// endpoint is touched only on the I/O thread: reach it through Post(). The rest of the daemon never
// blocks on serial I/O.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "fdm/common/result.h"
#include "fdm/hwlink/endpoint.h"
#include "fdm/hwlink/recorder.h"

namespace fdm::hwlink {

struct SerialOptions {
  // A device path (/dev/ttyUSB0, /dev/serial/by-id/..., a pty or a symlink to one), or
  // "usb-serial:SERIAL" for the USB adapter with that serial number, whatever tty it gets.
  // Resolved again at every reconnect.
  std::string device;
  uint32_t baud = 250000;
  bool exclusive = true;
  // The first retry after a loss; doubles up to reconnect_max.
  Duration reconnect_min = std::chrono::milliseconds(100);
  Duration reconnect_max = std::chrono::seconds(5);
  // Optional: every byte read and written, with its time. Used on the I/O thread only; must
  // outlive the transport.
  Recorder* recorder = nullptr;
  bool host_side = true;  // the direction recorded for bytes written
  // Optional: opens the device itself, instead of opening `device`, and returns an open file
  // descriptor that the transport then owns and closes (a pty master its caller created; the
  // simulator serves its link so). Called at the first open and at every reconnect; a failure
  // counts as a failed open. `device` then only names the line in status and messages.
  std::function<Result<int>()> open;
};

// What the transport has been through (a snapshot).
struct TransportStatus {
  bool connected = false;
  std::string path;    // the device last opened
  uint64_t opens = 0;  // successful opens, the first included
  uint64_t disconnects = 0;
  uint64_t open_failures = 0;
  std::string last_error;
};

class SerialTransport {
 public:
  // Runs on the I/O thread after every burst of work (bytes read, timer, write done, Post).
  using Hook = std::function<void(TimePoint now)>;

  // Opens the device once (its failure is returned: NotFound, Unavailable when busy, IoError),
  // then starts the I/O thread. `endpoint` must outlive the transport.
  static Result<std::unique_ptr<SerialTransport>> Start(const SerialOptions& options,
                                                        LinkEndpoint& endpoint, Hook hook = {});
  ~SerialTransport();  // Stop()
  SerialTransport(const SerialTransport&) = delete;
  SerialTransport& operator=(const SerialTransport&) = delete;

  // Runs `fn` on the I/O thread, then sends what it produced and re-arms the timer.
  void Post(std::function<void()> fn);
  // Closes the device as if it had vanished (a cable pulled): the endpoint is told, and the
  // device is reopened with back-off as after any loss. `why` becomes status().last_error.
  void Disconnect(std::string why);
  // Closes the device and joins the I/O thread. Idempotent.
  void Stop();
  TransportStatus status() const;

 private:
  struct Impl;  // the Asio state; defined in serial_transport.cc only
  explicit SerialTransport(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace fdm::hwlink
