// SerialTransport: carries a LinkEndpoint (host or machine session) over a serial device with
// Boost.Asio, either on an I/O thread of its own or on an io_context its caller runs. The port
// is opened exclusively (TIOCEXCL), in raw mode, 8N1 without flow control, at any baud rate
// (termios2), with stale input flushed. Reads feed OnBytes, a timer armed at NextDeadline()
// calls OnTimer, and writes drain TakeOutbox one frame at a time. When the device vanishes (a
// USB adapter unplugged, a pty closed) the endpoint is told, and the device is reopened with
// exponential back-off until it returns. Both modes share every line of this behaviour.
//
// Thread model. The transport's callbacks are the endpoint's methods, the hook, the functions
// given to Post(), `SerialOptions::open` after the first open, and the recorder. They run one
// at a time, on a strand of the transport's own:
//   - own-thread mode (`SerialOptions::io` null): on the transport's I/O thread;
//   - shared mode (`SerialOptions::io` set): on whichever threads run that io_context, never
//     two at once, so N transports (and anything else, an HTTP server) share one context and
//     as many threads as its owner gives it. No thread is started.
// The endpoint is touched only by those callbacks (and, in own-thread mode, by Start's first
// OnTransportUp): reach it through Post(). The rest of the daemon never blocks on serial I/O.
//
// Thread-safety: Post(), Disconnect(), status() and Stop() may be called from any thread,
// Stop() from several at once.
//   - Shared mode, from outside the transport's callbacks (another thread, a handler of the
//     context, a callback of another transport): Stop() closes the transport itself, under its
//     run mutex, and posts nothing, so it never waits for the context to run (a stopped context
//     will do); it waits only for a callback of this transport running on another thread at
//     that moment to return. Functions posted and not yet run are dropped.
//   - Own-thread mode, from outside its callbacks: as always, it closes on the I/O thread after
//     the functions posted before it, and joins the thread.
//   - Either mode, from inside one of its own callbacks: it closes at once, and the running
//     callback is the last; in own-thread mode the destructor joins the thread later.
// Once Stop() has returned (or that callback has) no callback of the transport runs again, so
// the endpoint, what the hook captured and the recorder may go.
// REQUIRES: callbacks of two transports do not Stop each other at the same time (each would
// wait for the other's callback to return).
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "fdm/common/result.h"
#include "fdm/hwlink/endpoint.h"
#include "fdm/hwlink/recorder.h"

namespace boost::asio {
class io_context;  // Asio itself is included by serial_transport.cc only
}  // namespace boost::asio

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
  // Optional: every byte read and written, with its time. Used by the transport's callbacks
  // only; must outlive the transport.
  Recorder* recorder = nullptr;
  bool host_side = true;  // the direction recorded for bytes written
  // Optional: opens the device itself, instead of opening `device`, and returns an open file
  // descriptor that the transport then owns and closes (a pty master its caller created; the
  // simulator serves its link so). Called at the first open (on the thread calling Start) and
  // at every reconnect (as a callback); a failure counts as a failed open. `device` then only
  // names the line in status and messages.
  std::function<Result<int>()> open;
  // Optional: run on this io_context (shared mode) instead of an I/O thread of the transport's
  // own. Whoever owns it runs it, on one thread or more. REQUIRES: it outlives the transport.
  // Handlers of a stopped transport still queued on it hold only the transport's own state and
  // release it when they run (they return at once) or when the context is destroyed.
  boost::asio::io_context* io = nullptr;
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
  // Runs as a callback after every burst of work (bytes read, timer, write done, Post).
  using Hook = std::function<void(TimePoint now)>;

  // Opens the device once, on the calling thread (its failure is returned: NotFound,
  // Unavailable when busy, IoError; InvalidArgument for a zero baud rate or back-off), then
  // starts the I/O thread, or in shared mode posts its first read to `options.io`. In
  // own-thread mode the endpoint's first OnTransportUp happens inside Start; in shared mode
  // it is the first callback on the context. REQUIRES: `endpoint` outlives the transport, or
  // at least its Stop().
  static Result<std::unique_ptr<SerialTransport>> Start(const SerialOptions& options,
                                                        LinkEndpoint& endpoint, Hook hook = {});
  // Stop(). Shared mode: safe from any thread, inside the transport's own callbacks too.
  // Own-thread mode: REQUIRES not called from the transport's own callbacks (it joins their
  // thread).
  ~SerialTransport();
  SerialTransport(const SerialTransport&) = delete;
  SerialTransport& operator=(const SerialTransport&) = delete;

  // Runs `fn` as a callback, then sends what it produced and re-arms the timer. Functions
  // still queued once the transport has stopped are dropped without running.
  void Post(std::function<void()> fn);
  // Closes the device as if it had vanished (a cable pulled): the endpoint is told, and the
  // device is reopened with back-off as after any loss. `why` becomes status().last_error.
  void Disconnect(std::string why);
  // Closes the device and ends the transport's callbacks for good (see Thread-safety above);
  // in own-thread mode, from outside its callbacks, joins the I/O thread. Idempotent.
  void Stop();
  TransportStatus status() const;

 private:
  struct Impl;  // the Asio state; defined in serial_transport.cc only
  explicit SerialTransport(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace fdm::hwlink
