// The only Boost.Asio code of the link. <utility> first: Boost 1.74's Asio with GCC 12 in C++20
// needs it before <boost/asio.hpp>.
#include <utility>

#include <boost/asio.hpp>

#include <fcntl.h>
#include <sys/ioctl.h>
#include <termios.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <functional>
#include <memory>
#include <span>
#include <thread>
#include <vector>

#include "fdm/common/thread_annotations.h"
#include "fdm/hwlink/serial_baud.h"
#include "fdm/hwlink/serial_transport.h"
#include "fdm/hwlink/usb_discovery.h"

namespace fdm::hwlink {

namespace asio = boost::asio;
using boost::system::error_code;

namespace {

// Raw 8N1, receiver on, modem lines ignored, no flow control, reads return what is there.
Status ConfigureRaw(int fd) {
  termios t{};
  if (tcgetattr(fd, &t) != 0)
    return Status::IoError(std::string("tcgetattr: ") + std::strerror(errno));
  cfmakeraw(&t);
  t.c_cflag |= CLOCAL | CREAD;
  t.c_cflag &= ~static_cast<tcflag_t>(CRTSCTS | CSTOPB | PARENB);
  t.c_iflag &= ~static_cast<tcflag_t>(IXON | IXOFF | IXANY);
  t.c_cc[VMIN] = 1;
  t.c_cc[VTIME] = 0;
  if (tcsetattr(fd, TCSANOW, &t) != 0) {
    return Status::IoError(std::string("tcsetattr: ") + std::strerror(errno));
  }
  return Status::Ok();
}

// Maps an open failure to a Status: a missing device is NotFound, a busy one Unavailable.
Status OpenError(const std::string& path, const error_code& ec) {
  const std::string m = path + ": " + ec.message();
  if (ec == boost::system::errc::no_such_file_or_directory ||
      ec == boost::system::errc::no_such_device) {
    return Status::NotFound(m);
  }
  if (ec == boost::system::errc::device_or_resource_busy) return Status::Unavailable(m);
  return Status::IoError(m);
}

// The transport's state, shared by its handlers: each holds it alive until it has run or been
// destroyed, so a handler still queued on a shared io_context after the transport is gone finds
// it there (and stopped). Every handler runs on `strand` with `run_mu` held (OnStrand), so the
// state below is GUARDED_BY(run_mu) while the strand keeps the handlers from contending for it;
// the mutex is what lets Stop() close the transport from any thread without the context.
// Lock order: run_mu before mu.
struct Core : std::enable_shared_from_this<Core> {
  using Hook = SerialTransport::Hook;

  Core(const SerialOptions& o, LinkEndpoint& e, Hook h, asio::io_context& io)
      : options(o),
        strand(asio::make_strand(io)),
        endpoint(&e),
        hook(std::move(h)),
        open(std::move(options.open)),
        backoff(o.reconnect_min) {}

  // ---- Constant after construction (options.open is moved into `open`).
  SerialOptions options;
  const asio::strand<asio::io_context::executor_type> strand;

  // ---- Touched by the handlers (and by Stop), under run_mu.
  Mutex run_mu;
  LinkEndpoint* const endpoint PT_GUARDED_BY(run_mu);
  Hook hook GUARDED_BY(run_mu);
  std::function<Result<int>()> open GUARDED_BY(run_mu);
  asio::serial_port port GUARDED_BY(run_mu){strand};
  asio::steady_timer deadline GUARDED_BY(run_mu){strand};
  asio::steady_timer reconnect GUARDED_BY(run_mu){strand};
  std::array<uint8_t, 4096> read_buffer GUARDED_BY(run_mu){};
  std::vector<uint8_t> write_buffer GUARDED_BY(run_mu);
  size_t written GUARDED_BY(run_mu) = 0;  // of write_buffer
  bool writing GUARDED_BY(run_mu) = false;
  bool stopping GUARDED_BY(run_mu) = false;
  uint64_t epoch GUARDED_BY(run_mu) = 0;  // one per open; completions of an older one are ignored
  TimePoint armed GUARDED_BY(run_mu) = kNever;
  Duration backoff GUARDED_BY(run_mu);

  // ---- Shared with the threads that ask for status().
  mutable Mutex mu;
  TransportStatus status GUARDED_BY(mu);

  // `fn` as a handler of this transport: on its strand, with run_mu held, skipped once the
  // transport has stopped. The thread-safety analysis does not see through std::bind_front;
  // the lock taken here is what the bound methods REQUIRE.
  template <typename Fn>
  auto OnStrand(Fn fn) {
    return asio::bind_executor(
        strand, [self = shared_from_this(), fn = std::move(fn)](auto&&... args) mutable {
          MutexLock lock(self->run_mu);
          if (self->stopping) return;
          fn(args...);
          // Stopped by the callback that just ran: its captures go now that it has returned
          // (still on the strand, so a Stop from their destructors closes nothing twice).
          if (self->stopping) self->TakeCallbacks();
        });
  }

  Status OpenDevice() REQUIRES(run_mu) EXCLUDES(mu);
  Status Configure(int fd) REQUIRES(run_mu);
  void Begin(bool announce) REQUIRES(run_mu);
  void StartRead() REQUIRES(run_mu);
  void OnRead(uint64_t e, const error_code& ec, size_t n) REQUIRES(run_mu);
  void Record(bool sent, std::span<const uint8_t> bytes, TimePoint now) REQUIRES(run_mu);
  void Pump(TimePoint now) REQUIRES(run_mu);
  void StartWrite(TimePoint now) REQUIRES(run_mu);
  void WriteSome() REQUIRES(run_mu);
  void OnWrite(uint64_t e, const error_code& ec, size_t n) REQUIRES(run_mu);
  void ArmTimer() REQUIRES(run_mu);
  void OnDeadline(const error_code& ec) REQUIRES(run_mu);
  void RunPosted(const std::function<void()>& fn) REQUIRES(run_mu);
  void OnDisconnectRequest(const std::string& why) REQUIRES(run_mu) EXCLUDES(mu);
  void Disconnect(const std::string& why) REQUIRES(run_mu) EXCLUDES(mu);
  void ScheduleReconnect() REQUIRES(run_mu);
  void OnReconnect(const error_code& ec) REQUIRES(run_mu) EXCLUDES(mu);
  void Close() REQUIRES(run_mu) EXCLUDES(mu);
  // The user's callbacks, out of the transport once it has stopped. Their captures'
  // destructors may reach this transport again (Stop it): off the strand, the caller destroys
  // them with run_mu released.
  struct Callbacks {
    Hook hook;
    std::function<Result<int>()> open;
  };
  Callbacks TakeCallbacks() REQUIRES(run_mu);
  void SetStatus(bool connected, const std::string& error, bool failure) EXCLUDES(mu);

  // The first open, on the thread calling Start; `announce` tells the endpoint at once.
  Status OpenFirst(bool announce) EXCLUDES(run_mu, mu) {
    MutexLock lock(run_mu);
    FDM_RETURN_IF_ERROR(OpenDevice());
    if (announce) endpoint->OnTransportUp(Clock::now());
    return Status::Ok();
  }
  // Stop from a thread outside this transport's callbacks: waits for one that runs elsewhere.
  void StopFromOutside() EXCLUDES(run_mu, mu) {
    Callbacks released;  // destroyed after the lock is released
    MutexLock lock(run_mu);
    Close();
    released = TakeCallbacks();
  }
  // Stop from inside one of this transport's callbacks: OnStrand, further up this thread's
  // stack, holds run_mu (the analysis cannot know that strand.running_in_this_thread() says
  // so), and releases the callbacks once the running one has returned.
  void StopFromCallback() NO_THREAD_SAFETY_ANALYSIS { Close(); }
};

Status Core::OpenDevice() {
  error_code ec;
  std::string path = options.device;
  if (open) {
    FDM_ASSIGN_OR_RETURN(const int fd, open());
    if (stopping) {  // `open` stopped the transport
      ::close(fd);
      return Status::Unavailable(path + ": the transport has stopped");
    }
    port.assign(fd, ec);
    if (ec) {
      ::close(fd);
      return Status::IoError(path + ": " + ec.message());
    }
  } else {
    FDM_ASSIGN_OR_RETURN(path, ResolveDevice(options.device));
    port.open(path, ec);
    if (ec) return OpenError(path, ec);
  }
  Status configured = Configure(port.native_handle());
  if (!configured.ok()) {
    port.close(ec);
    return configured.WithContext(path);
  }
  ++epoch;
  writing = false;
  {
    MutexLock lock(mu);
    status.path = path;
    status.opens += 1;
  }
  SetStatus(true, "", false);
  return Status::Ok();
}

Status Core::Configure(int fd) {
  // Asio opens without O_EXCL semantics for ttys; TIOCEXCL makes further opens fail (EBUSY).
  if (options.exclusive && ioctl(fd, TIOCEXCL) != 0) {
    return Status::IoError(std::string("TIOCEXCL: ") + std::strerror(errno));
  }
  FDM_RETURN_IF_ERROR(ConfigureRaw(fd));
  FDM_RETURN_IF_ERROR(SetBaudRate(fd, options.baud));
  // Bytes that sat in the driver before we opened belong to nobody: drop them.
  if (tcflush(fd, TCIOFLUSH) != 0) {
    return Status::IoError(std::string("tcflush: ") + std::strerror(errno));
  }
  return Status::Ok();
}

void Core::Begin(bool announce) {
  const TimePoint now = Clock::now();
  if (announce) endpoint->OnTransportUp(now);
  StartRead();
  Pump(now);
}

// Each step below returns at once when a callback it made (the endpoint, the hook) stopped the
// transport, so nothing touches the endpoint after that.
void Core::StartRead() {
  if (stopping || !port.is_open()) return;
  port.async_read_some(asio::buffer(read_buffer),
                       OnStrand(std::bind_front(&Core::OnRead, this, epoch)));
}

void Core::OnRead(uint64_t e, const error_code& ec, size_t n) {
  if (e != epoch) return;  // a read of a port since closed
  if (ec) return Disconnect("read: " + ec.message());
  const TimePoint now = Clock::now();
  std::span<const uint8_t> bytes(read_buffer.data(), n);
  Record(false, bytes, now);
  endpoint->OnBytes(bytes, now);
  Pump(now);
  StartRead();
}

void Core::Record(bool sent, std::span<const uint8_t> bytes, TimePoint now) {
  if (!options.recorder) return;
  const bool to_machine = sent == options.host_side;
  options.recorder->Record(to_machine ? Direction::kHostToMachine : Direction::kMachineToHost,
                           bytes, now);
}

void Core::Pump(TimePoint now) {
  if (stopping) return;
  StartWrite(now);
  ArmTimer();
  if (hook) hook(now);
}

void Core::StartWrite(TimePoint now) {
  if (stopping || writing || !port.is_open()) return;
  write_buffer.clear();
  endpoint->TakeOutbox(now, write_buffer);
  if (write_buffer.empty()) return;
  Record(true, write_buffer, now);
  writing = true;
  written = 0;
  WriteSome();
}

// One write_some at a time rather than asio::async_write: its intermediate steps would touch
// the port outside OnStrand, where Stop() could be closing it.
void Core::WriteSome() {
  port.async_write_some(asio::buffer(write_buffer.data() + written, write_buffer.size() - written),
                        OnStrand(std::bind_front(&Core::OnWrite, this, epoch)));
}

void Core::OnWrite(uint64_t e, const error_code& ec, size_t n) {
  if (e != epoch) return;
  if (ec) {
    writing = false;
    return Disconnect("write: " + ec.message());
  }
  written += n;
  if (written < write_buffer.size()) return WriteSome();
  writing = false;
  Pump(Clock::now());
}

void Core::ArmTimer() {
  if (stopping) return;
  const TimePoint t = endpoint->NextDeadline();
  if (t == armed) return;
  armed = t;
  if (t == kNever) {
    deadline.cancel();
    return;
  }
  deadline.expires_at(t);
  deadline.async_wait(OnStrand(std::bind_front(&Core::OnDeadline, this)));
}

void Core::OnDeadline(const error_code& ec) {
  if (ec) return;  // re-armed
  armed = kNever;
  const TimePoint now = Clock::now();
  endpoint->OnTimer(now);
  Pump(now);
}

void Core::RunPosted(const std::function<void()>& fn) {
  fn();
  Pump(Clock::now());
}

void Core::OnDisconnectRequest(const std::string& why) {
  if (port.is_open()) Disconnect(why);
}

void Core::Disconnect(const std::string& why) {
  error_code ignored;
  port.close(ignored);
  ++epoch;
  writing = false;
  {
    MutexLock lock(mu);
    status.disconnects += 1;
  }
  SetStatus(false, why, false);
  const TimePoint now = Clock::now();
  endpoint->OnTransportDown(now);
  backoff = options.reconnect_min;
  ScheduleReconnect();
  Pump(now);
}

void Core::ScheduleReconnect() {
  if (stopping) return;
  reconnect.expires_after(backoff);
  reconnect.async_wait(OnStrand(std::bind_front(&Core::OnReconnect, this)));
}

void Core::OnReconnect(const error_code& ec) {
  if (ec) return;
  Status opened = OpenDevice();
  if (stopping) return;
  if (!opened.ok()) {
    SetStatus(false, opened.message(), true);
    backoff = std::min(backoff * 2, options.reconnect_max);
    return ScheduleReconnect();
  }
  const TimePoint now = Clock::now();
  endpoint->OnTransportUp(now);
  StartRead();
  Pump(now);
}

void Core::Close() {
  if (stopping) return;
  stopping = true;
  error_code ignored;
  port.close(ignored);
  deadline.cancel();
  reconnect.cancel();
  SetStatus(false, "stopped", false);
}

Core::Callbacks Core::TakeCallbacks() {
  Callbacks taken{std::move(hook), std::move(open)};
  hook = nullptr;
  open = nullptr;
  return taken;
}

void Core::SetStatus(bool connected, const std::string& error, bool failure) {
  MutexLock lock(mu);
  status.connected = connected;
  if (!error.empty()) status.last_error = error;
  if (failure) status.open_failures += 1;
}

// Own-thread mode: the io_context and the thread that runs it until Join().
struct OwnThread {
  asio::io_context io{1};
  Mutex mu;  // Join() holds it, so concurrent Stop() calls all return after the thread ended
  asio::executor_work_guard<asio::io_context::executor_type> work GUARDED_BY(mu){io.get_executor()};
  std::thread thread GUARDED_BY(mu);

  void Run() EXCLUDES(mu) {
    MutexLock lock(mu);
    thread = std::thread([this] {
      // Handlers do not throw; an exception here is a bug, and it must not vanish silently.
      try {
        io.run();
      } catch (const std::exception& e) {
        std::fprintf(stderr, "hwlink: I/O thread stopped: %s\n", e.what());
      }
    });
  }
  // After the transport closed: its handlers run out, and so does the thread.
  void Join() EXCLUDES(mu) {
    MutexLock lock(mu);
    work.reset();
    if (thread.joinable()) thread.join();
  }
};

}  // namespace

struct SerialTransport::Impl {
  std::unique_ptr<OwnThread> own;  // own-thread mode only; destroyed after `core`
  std::shared_ptr<Core> core;
};

SerialTransport::SerialTransport(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

Result<std::unique_ptr<SerialTransport>> SerialTransport::Start(const SerialOptions& options,
                                                                LinkEndpoint& endpoint, Hook hook) {
  if (options.baud == 0) return Status::InvalidArgument("baud rate must be positive");
  if (options.reconnect_min <= Duration{0} || options.reconnect_max < options.reconnect_min) {
    return Status::InvalidArgument("reconnect back-off needs 0 < min <= max");
  }
  auto impl = std::make_unique<Impl>();
  if (!options.io) impl->own = std::make_unique<OwnThread>();
  asio::io_context& io = options.io ? *options.io : impl->own->io;
  impl->core = std::make_shared<Core>(options, endpoint, std::move(hook), io);
  Core& core = *impl->core;
  // The first open happens here, before any handler exists, so its failure can be returned.
  // Own-thread mode tells the endpoint at once, as before its thread exists; shared mode in
  // the first handler, so that the endpoint is called on the context's threads only.
  const bool shared = options.io != nullptr;
  FDM_RETURN_IF_ERROR(core.OpenFirst(/*announce=*/!shared));
  asio::post(core.OnStrand(std::bind_front(&Core::Begin, &core, shared)));
  if (impl->own) impl->own->Run();
  return std::unique_ptr<SerialTransport>(new SerialTransport(std::move(impl)));
}

SerialTransport::~SerialTransport() { Stop(); }

void SerialTransport::Post(std::function<void()> fn) {
  Core& core = *impl_->core;
  asio::post(core.OnStrand(std::bind_front(&Core::RunPosted, &core, std::move(fn))));
}

void SerialTransport::Disconnect(std::string why) {
  Core& core = *impl_->core;
  asio::post(core.OnStrand(std::bind_front(&Core::OnDisconnectRequest, &core, std::move(why))));
}

void SerialTransport::Stop() {
  Core& core = *impl_->core;
  if (core.strand.running_in_this_thread()) return core.StopFromCallback();
  if (impl_->own) {
    // Its own thread always runs: it closes there, after the functions posted before, and ends.
    asio::post(core.OnStrand(std::bind_front(&Core::Close, &core)));
    impl_->own->Join();
  }
  core.StopFromOutside();  // own thread: closed already; releases what is left
}

TransportStatus SerialTransport::status() const {
  const Core& core = *impl_->core;
  MutexLock lock(core.mu);
  return core.status;
}

}  // namespace fdm::hwlink
