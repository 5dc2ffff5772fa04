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
#include <cstring>
#include <thread>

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

}  // namespace

struct SerialTransport::Impl {
  Impl(const SerialOptions& o, LinkEndpoint& e, Hook h)
      : options(o), endpoint(e), hook(std::move(h)), backoff(o.reconnect_min) {}

  // ---- Constant after construction.
  SerialOptions options;
  LinkEndpoint& endpoint;
  Hook hook;

  // ---- Used on the I/O thread only.
  asio::io_context io{1};
  asio::serial_port port{io};
  asio::steady_timer deadline{io};
  asio::steady_timer reconnect{io};
  asio::executor_work_guard<asio::io_context::executor_type> work{io.get_executor()};
  std::array<uint8_t, 4096> read_buffer{};
  bool writing = false;
  bool stopping = false;
  uint64_t epoch = 0;  // one per open; completions of an older epoch are ignored
  TimePoint armed = kNever;
  Duration backoff;

  // ---- The I/O thread; Stop() holds stop_mu while it joins, so concurrent Stop() calls are
  // safe and every one returns after the thread has ended.
  Mutex stop_mu;
  std::thread thread GUARDED_BY(stop_mu);

  // ---- Shared with the threads that ask for status().
  mutable Mutex mu;
  TransportStatus status GUARDED_BY(mu);

  Status Open() EXCLUDES(mu);
  Status Configure(int fd);
  void StartRead();
  void OnRead(uint64_t e, const error_code& ec, size_t n);
  void Pump(TimePoint now);
  void StartWrite(TimePoint now);
  void ArmTimer();
  void Disconnect(const std::string& why) EXCLUDES(mu);
  void ScheduleReconnect() EXCLUDES(mu);
  void Shutdown() EXCLUDES(mu);
  void SetStatus(bool connected, const std::string& error, bool failure) EXCLUDES(mu);
};

Status SerialTransport::Impl::Open() {
  error_code ec;
  std::string path = options.device;
  if (options.open) {
    FDM_ASSIGN_OR_RETURN(const int fd, options.open());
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
  endpoint.OnTransportUp(Clock::now());
  return Status::Ok();
}

Status SerialTransport::Impl::Configure(int fd) {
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

void SerialTransport::Impl::StartRead() {
  const uint64_t e = epoch;
  port.async_read_some(asio::buffer(read_buffer),
                       [this, e](const error_code& ec, size_t n) { OnRead(e, ec, n); });
}

void SerialTransport::Impl::OnRead(uint64_t e, const error_code& ec, size_t n) {
  if (e != epoch || stopping) return;  // a read of a port since closed
  if (ec) return Disconnect("read: " + ec.message());
  const TimePoint now = Clock::now();
  std::span<const uint8_t> bytes(read_buffer.data(), n);
  if (options.recorder) {
    options.recorder->Record(
        options.host_side ? Direction::kMachineToHost : Direction::kHostToMachine, bytes, now);
  }
  endpoint.OnBytes(bytes, now);
  Pump(now);
  StartRead();
}

void SerialTransport::Impl::Pump(TimePoint now) {
  if (stopping) return;
  if (port.is_open() && !writing) StartWrite(now);
  ArmTimer();
  if (hook) hook(now);
}

void SerialTransport::Impl::StartWrite(TimePoint now) {
  auto buffer = std::make_shared<std::vector<uint8_t>>();
  endpoint.TakeOutbox(now, *buffer);
  if (buffer->empty()) return;
  if (options.recorder) {
    options.recorder->Record(
        options.host_side ? Direction::kHostToMachine : Direction::kMachineToHost, *buffer, now);
  }
  writing = true;
  const uint64_t e = epoch;
  asio::async_write(port, asio::buffer(*buffer), [this, e, buffer](const error_code& ec, size_t) {
    if (e != epoch || stopping) return;
    writing = false;
    if (ec) return Disconnect("write: " + ec.message());
    Pump(Clock::now());
  });
}

void SerialTransport::Impl::ArmTimer() {
  const TimePoint t = endpoint.NextDeadline();
  if (t == armed) return;
  armed = t;
  if (t == kNever) {
    deadline.cancel();
    return;
  }
  deadline.expires_at(t);
  deadline.async_wait([this](const error_code& ec) {
    if (ec || stopping) return;  // re-armed or stopping
    armed = kNever;
    const TimePoint now = Clock::now();
    endpoint.OnTimer(now);
    Pump(now);
  });
}

void SerialTransport::Impl::Disconnect(const std::string& why) {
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
  endpoint.OnTransportDown(now);
  backoff = options.reconnect_min;
  ScheduleReconnect();
  Pump(now);
}

void SerialTransport::Impl::ScheduleReconnect() {
  reconnect.expires_after(backoff);
  reconnect.async_wait([this](const error_code& ec) {
    if (ec || stopping) return;
    Status opened = Open();
    if (!opened.ok()) {
      SetStatus(false, opened.message(), true);
      backoff = std::min(backoff * 2, options.reconnect_max);
      return ScheduleReconnect();
    }
    StartRead();
    Pump(Clock::now());
  });
}

void SerialTransport::Impl::Shutdown() {
  stopping = true;
  error_code ignored;
  port.close(ignored);
  deadline.cancel();
  reconnect.cancel();
  work.reset();
  SetStatus(false, "stopped", false);
}

void SerialTransport::Impl::SetStatus(bool connected, const std::string& error, bool failure) {
  MutexLock lock(mu);
  status.connected = connected;
  if (!error.empty()) status.last_error = error;
  if (failure) status.open_failures += 1;
}

SerialTransport::SerialTransport(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

Result<std::unique_ptr<SerialTransport>> SerialTransport::Start(const SerialOptions& options,
                                                                LinkEndpoint& endpoint, Hook hook) {
  if (options.baud == 0) return Status::InvalidArgument("baud rate must be positive");
  if (options.reconnect_min <= Duration{0} || options.reconnect_max < options.reconnect_min) {
    return Status::InvalidArgument("reconnect back-off needs 0 < min <= max");
  }
  auto impl = std::make_unique<Impl>(options, endpoint, std::move(hook));
  // The first open happens here, before the thread exists, so its failure can be returned.
  FDM_RETURN_IF_ERROR(impl->Open());
  Impl* raw = impl.get();
  asio::post(raw->io, [raw] {
    raw->StartRead();
    raw->Pump(Clock::now());
  });
  {
    MutexLock lock(raw->stop_mu);
    raw->thread = std::thread([raw] {
      // Handlers do not throw; an exception here is a bug, and it must not vanish silently.
      try {
        raw->io.run();
      } catch (const std::exception& e) {
        std::fprintf(stderr, "hwlink: I/O thread stopped: %s\n", e.what());
      }
    });
  }
  return std::unique_ptr<SerialTransport>(new SerialTransport(std::move(impl)));
}

SerialTransport::~SerialTransport() { Stop(); }

void SerialTransport::Post(std::function<void()> fn) {
  Impl* raw = impl_.get();
  asio::post(raw->io, [raw, fn = std::move(fn)] {
    if (raw->stopping) return;
    fn();
    raw->Pump(Clock::now());
  });
}

void SerialTransport::Disconnect(std::string why) {
  Impl* raw = impl_.get();
  asio::post(raw->io, [raw, why = std::move(why)] {
    if (raw->stopping || !raw->port.is_open()) return;
    raw->Disconnect(why);
  });
}

void SerialTransport::Stop() {
  Impl* raw = impl_.get();
  MutexLock lock(raw->stop_mu);
  if (!raw->thread.joinable()) return;
  asio::post(raw->io, [raw] { raw->Shutdown(); });
  raw->thread.join();
}

TransportStatus SerialTransport::status() const {
  MutexLock lock(impl_->mu);
  return impl_->status;
}

}  // namespace fdm::hwlink
