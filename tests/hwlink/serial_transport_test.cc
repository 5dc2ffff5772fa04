// SerialTransport over real pseudo-terminals: raw mode at a non-standard baud rate, exclusive
// open, stale input flushed, a session carried both ways, and reconnection when the device
// vanishes and returns (a pty closed, a new one behind the same symlink).
#include "fdm/hwlink/serial_transport.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <pty.h>
#include <sys/ioctl.h>
#include <termios.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <thread>

#include "fdm/common/thread_annotations.h"
#include "fdm/hwlink/frame_codec.h"
#include "fdm/hwlink/host_session.h"
#include "fdm/hwlink/serial_baud.h"

namespace fdm::hwlink {
namespace {

using namespace std::chrono_literals;

namespace fs = std::filesystem;

// A pty pair whose line discipline is raw from the start (no echo, no CR/LF translation).
struct Pty {
  int master = -1;
  std::string slave_path;

  Pty() {
    termios raw{};
    cfmakeraw(&raw);
    int slave = -1;
    char name[128];
    if (openpty(&master, &slave, name, &raw, nullptr) != 0) return;
    slave_path = name;
    close(slave);  // the transport opens it by name
  }
  ~Pty() { Close(); }
  void Close() {
    if (master >= 0) close(master);
    master = -1;
  }
  // Reads what is there within `timeout`.
  std::vector<uint8_t> Read(std::chrono::milliseconds timeout) {
    std::vector<uint8_t> out;
    pollfd p{master, POLLIN, 0};
    while (poll(&p, 1, static_cast<int>(timeout.count())) > 0 && (p.revents & POLLIN)) {
      uint8_t buf[512];
      ssize_t n = read(master, buf, sizeof buf);
      if (n <= 0) break;
      out.insert(out.end(), buf, buf + n);
      timeout = std::chrono::milliseconds(20);
    }
    return out;
  }
};

// An endpoint that records what the transport does to it. Thread-safe for the test to read.
class RecordingEndpoint final : public LinkEndpoint {
 public:
  void OnBytes(std::span<const uint8_t> bytes, TimePoint) override EXCLUDES(mu_) {
    MutexLock lock(mu_);
    received_.insert(received_.end(), bytes.begin(), bytes.end());
  }
  void OnTimer(TimePoint) override {}
  void TakeOutbox(TimePoint, std::vector<uint8_t>& out) override EXCLUDES(mu_) {
    MutexLock lock(mu_);
    out.insert(out.end(), to_send_.begin(), to_send_.end());
    to_send_.clear();
  }
  TimePoint NextDeadline() const override { return kNever; }
  void OnTransportUp(TimePoint) override { ups += 1; }
  void OnTransportDown(TimePoint) override { downs += 1; }
  std::string DumpDiagnostics(TimePoint) const override { return {}; }

  std::vector<uint8_t> Received() EXCLUDES(mu_) {
    MutexLock lock(mu_);
    return received_;
  }
  // Bytes for the next TakeOutbox.
  void Send(std::vector<uint8_t> bytes) EXCLUDES(mu_) {
    MutexLock lock(mu_);
    to_send_ = std::move(bytes);
  }

  std::atomic<int> ups{0}, downs{0};

 private:
  Mutex mu_;
  std::vector<uint8_t> received_ GUARDED_BY(mu_);
  std::vector<uint8_t> to_send_ GUARDED_BY(mu_);
};

// Waits up to `limit` for `pred`.
template <typename Pred>
bool WaitFor(Pred pred, std::chrono::milliseconds limit = std::chrono::milliseconds(3000)) {
  const auto end = Clock::now() + limit;
  while (Clock::now() < end) {
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return pred();
}

SerialOptions Options(const std::string& device) {
  SerialOptions o;
  o.device = device;
  o.baud = 250000;
  o.reconnect_min = 10ms;
  o.reconnect_max = 50ms;
  return o;
}

TEST(SerialTransport, OpensRawExclusiveAtANonStandardBaudRate) {
  Pty pty;
  ASSERT_GE(pty.master, 0);
  RecordingEndpoint ep;
  auto t = SerialTransport::Start(Options(pty.slave_path), ep);
  ASSERT_TRUE(t) << t.error().ToString();
  EXPECT_EQ(ep.ups.load(), 1);
  Result<uint32_t> baud = GetBaudRate(pty.master);
  ASSERT_TRUE(baud);
  EXPECT_EQ(*baud, 250000u);  // termios2: no B-constant exists for it
  termios tio{};
  ASSERT_EQ(tcgetattr(pty.master, &tio), 0);
  EXPECT_EQ(tio.c_lflag & (ICANON | ECHO), 0u);
  EXPECT_EQ(tio.c_cflag & CSIZE, static_cast<tcflag_t>(CS8));
  // TIOCEXCL is set (root may still open the device, so ask the flag itself).
  int fd = open(pty.slave_path.c_str(), O_RDWR | O_NOCTTY);
  if (fd >= 0) {
    int excl = 0;
    ASSERT_EQ(ioctl(fd, TIOCGEXCL, &excl), 0);
    EXPECT_EQ(excl, 1);
    close(fd);
  } else {
    EXPECT_EQ(errno, EBUSY);
  }
  EXPECT_TRUE((*t)->status().connected);
  EXPECT_EQ((*t)->status().path, pty.slave_path);
}

TEST(SerialTransport, BytesFlowBothWaysAndStaleInputIsFlushed) {
  Pty pty;
  ASSERT_GE(pty.master, 0);
  // Written before anyone opened the device: must not reach the endpoint.
  const uint8_t stale[] = {'s', 't', 'a', 'l', 'e'};
  ASSERT_EQ(write(pty.master, stale, sizeof stale), 5);
  RecordingEndpoint ep;
  auto t = SerialTransport::Start(Options(pty.slave_path), ep);
  ASSERT_TRUE(t);
  const uint8_t fresh[] = {0x7E, 0x00, 0x13, 0x37};
  ASSERT_EQ(write(pty.master, fresh, sizeof fresh), 4);
  ASSERT_TRUE(WaitFor([&] { return ep.Received().size() >= 4; }));
  EXPECT_EQ(ep.Received(), std::vector<uint8_t>(fresh, fresh + 4));
  // CR, LF and XON pass untouched in raw mode.
  (*t)->Post([&] { ep.Send({1, 2, 3, 0x0D, 0x0A, 0x11}); });
  EXPECT_EQ(pty.Read(std::chrono::milliseconds(1000)),
            (std::vector<uint8_t>{1, 2, 3, 0x0D, 0x0A, 0x11}));
}

TEST(SerialTransport, MissingDeviceIsNotFound) {
  RecordingEndpoint ep;
  auto t = SerialTransport::Start(Options("/dev/does-not-exist-hwlink"), ep);
  ASSERT_FALSE(t);
  EXPECT_EQ(t.error().code(), StatusCode::kNotFound);
  auto u = SerialTransport::Start(Options("usb-serial:NO-SUCH-ADAPTER"), ep);
  ASSERT_FALSE(u);
  EXPECT_EQ(u.error().code(), StatusCode::kNotFound);
  EXPECT_NE(u.error().message().find("NO-SUCH-ADAPTER"), std::string::npos);
}

TEST(SerialTransport, ReconnectsWhenTheDeviceReturns) {
  const fs::path link = fs::temp_directory_path() / ("hwlink_tty_" + std::to_string(getpid()));
  auto pty = std::make_unique<Pty>();
  fs::remove(link);
  fs::create_symlink(pty->slave_path, link);
  RecordingEndpoint ep;
  auto t = SerialTransport::Start(Options(link.string()), ep);
  ASSERT_TRUE(t) << t.error().ToString();
  // Unplug: the pty and its name disappear, as a USB adapter's node does (were the name left,
  // a pty another process opens meanwhile could get the freed number behind it). The transport
  // notices and retries with back-off.
  pty->Close();
  fs::remove(link);
  ASSERT_TRUE(WaitFor([&] { return ep.downs.load() == 1; }));
  ASSERT_TRUE(WaitFor([&] { return (*t)->status().open_failures >= 1; }));
  EXPECT_FALSE((*t)->status().connected);
  // Replug: a new pty behind the same name.
  auto pty2 = std::make_unique<Pty>();
  fs::remove(link);
  fs::create_symlink(pty2->slave_path, link);
  ASSERT_TRUE(WaitFor([&] { return ep.ups.load() == 2; }));
  EXPECT_TRUE((*t)->status().connected);
  EXPECT_EQ((*t)->status().opens, 2u);
  EXPECT_EQ((*t)->status().disconnects, 1u);
  const uint8_t hi[] = {0x42};
  ASSERT_EQ(write(pty2->master, hi, 1), 1);
  ASSERT_TRUE(WaitFor([&] { return !ep.Received().empty(); }));
  (*t)->Stop();
  fs::remove(link);
}

TEST(SerialTransport, CarriesAHostSessionsHandshake) {
  Pty pty;
  HostSession host;
  auto t = SerialTransport::Start(Options(pty.slave_path), host);
  ASSERT_TRUE(t);
  std::vector<uint8_t> bytes = pty.Read(std::chrono::milliseconds(1000));
  FrameDecoder d;
  d.Feed(bytes);
  auto f = d.Next();
  ASSERT_TRUE(f.has_value());
  EXPECT_EQ(f->type, FrameType::kHello);
}

}  // namespace
}  // namespace fdm::hwlink
