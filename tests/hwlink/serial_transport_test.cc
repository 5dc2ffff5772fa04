// SerialTransport over real pseudo-terminals: raw mode at a non-standard baud rate, exclusive
// open, stale input flushed, a session carried both ways, reconnection when the device vanishes
// and returns (a pty closed, a new one behind the same symlink), the recorder, the `open`
// callback and Stop from the transport's own callback. Every test runs in both modes: on the
// transport's own I/O thread, and on an io_context the test runs (shared mode).
#include "fdm/hwlink/serial_transport.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <pty.h>
#include <sys/ioctl.h>
#include <termios.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <optional>
#include <thread>

#include "fdm/common/thread_annotations.h"
#include "fdm/hwlink/frame_codec.h"
#include "fdm/hwlink/host_session.h"
#include "fdm/hwlink/recorder.h"
#include "fdm/hwlink/serial_baud.h"
#include "transport_test_support.h"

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

using transport_test::WaitFor;

SerialOptions Options(const std::string& device) {
  SerialOptions o;
  o.device = device;
  o.baud = 250000;
  o.reconnect_min = 10ms;
  o.reconnect_max = 50ms;
  return o;
}

// A transport on a pty whose hook counts its calls.
struct HookedLine {
  Pty pty;
  RecordingEndpoint ep;
  std::atomic<int> hooks{0};
  std::unique_ptr<SerialTransport> t;
};

enum class Mode { kOwnThread, kShared };

// Runs each test with the transport on its own I/O thread, then on an io_context run by one
// thread of the test, as fdmd runs its loop.
class SerialTransportTest : public ::testing::TestWithParam<Mode> {
 protected:
  void SetUp() override {
    if (GetParam() == Mode::kShared) context_.emplace();
  }
  bool shared() const { return GetParam() == Mode::kShared; }
  // SerialTransport::Start in the mode under test.
  Result<std::unique_ptr<SerialTransport>> Start(SerialOptions options, LinkEndpoint& endpoint,
                                                 SerialTransport::Hook hook = {}) {
    if (context_) options.io = &context_->io();
    return SerialTransport::Start(options, endpoint, std::move(hook));
  }

  // Starts `line`'s transport with a hook that counts.
  void StartHooked(HookedLine& line);

 private:
  std::optional<transport_test::ContextThreads> context_;  // outlives the tests' transports
};

INSTANTIATE_TEST_SUITE_P(Modes, SerialTransportTest,
                         ::testing::Values(Mode::kOwnThread, Mode::kShared),
                         [](const ::testing::TestParamInfo<Mode>& mode) {
                           return mode.param == Mode::kShared ? "SharedContext" : "OwnThread";
                         });

TEST_P(SerialTransportTest, OpensRawExclusiveAtANonStandardBaudRate) {
  Pty pty;
  ASSERT_GE(pty.master, 0);
  RecordingEndpoint ep;
  auto t = Start(Options(pty.slave_path), ep);
  ASSERT_TRUE(t) << t.error().ToString();
  // Own thread: the endpoint is told inside Start; shared: in the first handler on the context.
  if (!shared()) {
    EXPECT_EQ(ep.ups.load(), 1);
  }
  ASSERT_TRUE(WaitFor([&] { return ep.ups.load() == 1; }));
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

TEST_P(SerialTransportTest, BytesFlowBothWaysAndStaleInputIsFlushed) {
  Pty pty;
  ASSERT_GE(pty.master, 0);
  // Written before anyone opened the device: must not reach the endpoint.
  const uint8_t stale[] = {'s', 't', 'a', 'l', 'e'};
  ASSERT_EQ(write(pty.master, stale, sizeof stale), 5);
  RecordingEndpoint ep;
  auto t = Start(Options(pty.slave_path), ep);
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

TEST_P(SerialTransportTest, MissingDeviceIsNotFound) {
  RecordingEndpoint ep;
  auto t = Start(Options("/dev/does-not-exist-hwlink"), ep);
  ASSERT_FALSE(t);
  EXPECT_EQ(t.error().code(), StatusCode::kNotFound);
  auto u = Start(Options("usb-serial:NO-SUCH-ADAPTER"), ep);
  ASSERT_FALSE(u);
  EXPECT_EQ(u.error().code(), StatusCode::kNotFound);
  EXPECT_NE(u.error().message().find("NO-SUCH-ADAPTER"), std::string::npos);
}

TEST_P(SerialTransportTest, ReconnectsWhenTheDeviceReturns) {
  const fs::path link = fs::temp_directory_path() / ("hwlink_tty_" + std::to_string(getpid()));
  auto pty = std::make_unique<Pty>();
  fs::remove(link);
  fs::create_symlink(pty->slave_path, link);
  RecordingEndpoint ep;
  auto t = Start(Options(link.string()), ep);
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

TEST_P(SerialTransportTest, CarriesAHostSessionsHandshake) {
  Pty pty;
  HostSession host;
  auto t = Start(Options(pty.slave_path), host);
  ASSERT_TRUE(t);
  std::vector<uint8_t> bytes = pty.Read(std::chrono::milliseconds(1000));
  FrameDecoder d;
  d.Feed(bytes);
  auto f = d.Next();
  ASSERT_TRUE(f.has_value());
  EXPECT_EQ(f->type, FrameType::kHello);
}

TEST_P(SerialTransportTest, RecordsEveryByteBothWays) {
  for (const bool host_side : {true, false}) {
    SCOPED_TRACE(host_side ? "host side" : "machine side");
    Pty pty;
    ASSERT_GE(pty.master, 0);
    RecordingEndpoint ep;
    Recorder recorder;
    SerialOptions o = Options(pty.slave_path);
    o.recorder = &recorder;
    o.host_side = host_side;
    auto t = Start(o, ep);
    ASSERT_TRUE(t) << t.error().ToString();
    const std::vector<uint8_t> in = {0x7E, 1, 2, 3}, out = {4, 5, 6};
    ASSERT_EQ(write(pty.master, in.data(), in.size()), 4);
    ASSERT_TRUE(WaitFor([&] { return ep.Received().size() >= in.size(); }));
    (*t)->Post([&] { ep.Send(out); });
    EXPECT_EQ(pty.Read(std::chrono::milliseconds(1000)), out);
    (*t)->Stop();  // no callback (and so no Record) runs after it
    Result<std::vector<RecordedChunk>> chunks = ParseRecording(recorder.contents());
    ASSERT_TRUE(chunks) << chunks.error().ToString();
    std::vector<uint8_t> read_back, written_back;
    const Direction written = host_side ? Direction::kHostToMachine : Direction::kMachineToHost;
    for (const RecordedChunk& c : *chunks) {
      std::vector<uint8_t>& v = c.direction == written ? written_back : read_back;
      v.insert(v.end(), c.bytes.begin(), c.bytes.end());
    }
    EXPECT_EQ(read_back, in);
    EXPECT_EQ(written_back, out);
  }
}

// Pty masters made by a transport's `open` callback; the slave goes to the transport.
class PtyFactory {
 public:
  ~PtyFactory() EXCLUDES(mu_) {
    MutexLock lock(mu_);
    for (int fd : masters_) close(fd);
  }
  Result<int> Open() EXCLUDES(mu_) {
    termios raw{};
    cfmakeraw(&raw);
    int master = -1, slave = -1;
    if (openpty(&master, &slave, nullptr, &raw, nullptr) != 0) {
      return Status::IoError(std::string("openpty: ") + std::strerror(errno));
    }
    MutexLock lock(mu_);
    masters_.push_back(master);
    return slave;
  }
  size_t opened() EXCLUDES(mu_) {
    MutexLock lock(mu_);
    return masters_.size();
  }
  int master(size_t i) EXCLUDES(mu_) {
    MutexLock lock(mu_);
    return masters_.at(i);
  }

 private:
  Mutex mu_;
  std::vector<int> masters_ GUARDED_BY(mu_);
};

TEST_P(SerialTransportTest, OpensThroughItsOpenCallbackAtEveryReconnect) {
  PtyFactory ptys;
  RecordingEndpoint ep;
  SerialOptions o = Options("callback-line");
  o.exclusive = false;
  o.open = [&ptys] { return ptys.Open(); };
  auto t = Start(o, ep);
  ASSERT_TRUE(t) << t.error().ToString();
  EXPECT_EQ(ptys.opened(), 1u);
  EXPECT_EQ((*t)->status().path, "callback-line");
  const uint8_t first[] = {0x11};
  ASSERT_EQ(write(ptys.master(0), first, 1), 1);
  ASSERT_TRUE(WaitFor([&] { return ep.Received().size() == 1; }));
  // A pulled cable: the transport closes the descriptor it owns and asks the callback again.
  (*t)->Disconnect("pulled");
  ASSERT_TRUE(WaitFor([&] { return ep.ups.load() == 2; }));
  EXPECT_EQ(ptys.opened(), 2u);
  EXPECT_EQ(ep.downs.load(), 1);
  EXPECT_EQ((*t)->status().opens, 2u);
  EXPECT_EQ((*t)->status().last_error, "pulled");
  const uint8_t second[] = {0x22};
  ASSERT_EQ(write(ptys.master(1), second, 1), 1);
  ASSERT_TRUE(WaitFor([&] { return ep.Received().size() == 2; }));
  EXPECT_EQ(ep.Received(), (std::vector<uint8_t>{0x11, 0x22}));
}

// After the line's transport stopped: bytes that arrive, a function posted and the hook all stay
// without effect, and the status says so.
void SerialTransportTest::StartHooked(HookedLine& line) {
  ASSERT_GE(line.pty.master, 0);
  auto t = Start(Options(line.pty.slave_path), line.ep, [&line](TimePoint) { ++line.hooks; });
  ASSERT_TRUE(t) << t.error().ToString();
  line.t = std::move(*t);
}

void ExpectNothingRunsAfterStop(HookedLine& line) {
  const int hooks_at_stop = line.hooks.load();
  std::atomic<bool> ran{false};
  line.t->Post([&ran] { ran = true; });
  const uint8_t late[] = {1, 2, 3};
  (void)!write(line.pty.master, late, sizeof late);
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_EQ(line.hooks.load(), hooks_at_stop) << "the hook ran after Stop";
  EXPECT_FALSE(ran.load()) << "a function posted after Stop ran";
  EXPECT_TRUE(line.ep.Received().empty());
  EXPECT_FALSE(line.t->status().connected);
  EXPECT_EQ(line.t->status().last_error, "stopped");
}

TEST_P(SerialTransportTest, StopFromItsOwnCallbackMakesThatCallbackTheLast) {
  HookedLine line;
  ASSERT_NO_FATAL_FAILURE(StartHooked(line));
  ASSERT_TRUE(WaitFor([&] { return line.hooks.load() >= 1; }));
  std::atomic<bool> stopped{false};
  SerialTransport* t = line.t.get();
  t->Post([&stopped, t] {
    t->Stop();  // closes at once: no wait for itself
    stopped = true;
  });
  ASSERT_TRUE(WaitFor([&] { return stopped.load(); }));
  ExpectNothingRunsAfterStop(line);  // not even the posted function's own hook
  line.t.reset();  // the destructor (own thread: joins the I/O thread) from the test's thread
}

TEST_P(SerialTransportTest, StopFromAnotherThreadWaitsForTheRunningCallback) {
  HookedLine line;
  ASSERT_NO_FATAL_FAILURE(StartHooked(line));
  std::atomic<bool> entered{false}, left{false};
  line.t->Post([&] {
    entered = true;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    left = true;
  });
  ASSERT_TRUE(WaitFor([&] { return entered.load(); }));
  line.t->Stop();
  EXPECT_TRUE(left.load()) << "Stop returned while a callback of the transport was running";
  ExpectNothingRunsAfterStop(line);
}

// Own-thread mode keeps its Stop: on the I/O thread, after what was posted before it.
TEST(SerialTransportOwnThread, StopRunsTheFunctionsPostedBeforeIt) {
  Pty pty;
  ASSERT_GE(pty.master, 0);
  RecordingEndpoint ep;
  auto t = SerialTransport::Start(Options(pty.slave_path), ep);
  ASSERT_TRUE(t) << t.error().ToString();
  std::atomic<int> ran{0};
  (*t)->Post([&ran] {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    ++ran;
  });
  (*t)->Post([&ran] { ++ran; });
  (*t)->Stop();
  EXPECT_EQ(ran.load(), 2);
}

}  // namespace
}  // namespace fdm::hwlink
