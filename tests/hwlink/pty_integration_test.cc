// The whole link over a real pty: a HostSession on a SerialTransport at one end, a
// MachineSession on a thread at the other, and between them a fault injector that flips bits
// (bit error rate 1e-4), drops 1 % of the bytes both ways, and five times pulls the cable (the
// pty is closed, a new one appears behind the same name, and the transport must reopen it).
// 100,000 commands must be executed exactly once, in order. The pty ignores the baud rate, so
// the run is not paced; the faults are drawn from a seeded generator.
#include <gtest/gtest.h>
#include <poll.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <random>
#include <thread>

#include "fdm/common/thread_annotations.h"
#include "fdm/hwlink/host_session.h"
#include "fdm/hwlink/machine_session.h"
#include "fdm/hwlink/serial_transport.h"

// GCC 12 reports a false -Wmaybe-uninitialized inside std::variant's move of a Road (its
// vector) when MakeProgram is inlined at -O2; the values are all initialised.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

namespace fdm::hwlink {
namespace {

using namespace std::chrono_literals;

namespace fs = std::filesystem;

constexpr size_t kCommands = 100000;
constexpr int kDisconnects = 5;
constexpr double kBitErrorRate = 1e-4;
constexpr double kDropRate = 0.01;

// A deterministic program of every command kind.
std::vector<Command> MakeProgram(size_t n) {
  std::mt19937 rng(2024);
  std::vector<Command> p;
  p.reserve(n);
  for (size_t i = 0; i < n; ++i) {
    const int32_t x = static_cast<int32_t>(rng() % 254000),
                  y = static_cast<int32_t>(rng() % 254000);
    switch (rng() % 8) {
      case 0:
        p.push_back(Travel{{x, y}, 2000});
        break;
      case 1:
        p.push_back(ZStep{static_cast<uint32_t>(i), 127});
        break;
      case 2:
        p.push_back(Dwell{static_cast<uint32_t>(rng() % 100)});
        break;
      case 3:
        p.push_back(SetTemperature{Heater::kLiquefier, 2700, false});
        break;
      default: {
        Road r{400, 1800, {{x, y}}};
        for (uint32_t k = rng() % 3; k > 0; --k) r.points.push_back({x + 500, y - 700});
        p.push_back(std::move(r));
      }
    }
  }
  return p;
}

// Flips bits and drops bytes in one direction, from its own seeded stream.
class FaultInjector {
 public:
  explicit FaultInjector(uint64_t seed) : rng_(seed), gap_(kBitErrorRate), drop_(kDropRate) {
    next_flip_ = gap_(rng_);
  }
  // Returns the bytes as they arrive on the far side.
  std::vector<uint8_t> Apply(std::span<const uint8_t> in) {
    std::vector<uint8_t> out;
    out.reserve(in.size());
    for (uint8_t b : in) {
      while (next_flip_ < 8) {
        b ^= static_cast<uint8_t>(1u << next_flip_);
        ++flips;
        next_flip_ += 1 + gap_(rng_);
      }
      next_flip_ -= 8;
      if (drop_(rng_)) {
        ++drops;
        continue;
      }
      out.push_back(b);
    }
    bytes += in.size();
    return out;
  }
  uint64_t flips = 0, drops = 0, bytes = 0;

 private:
  std::mt19937_64 rng_;
  std::geometric_distribution<uint64_t> gap_;
  std::bernoulli_distribution drop_;
  uint64_t next_flip_;
};

// The far end: a pty master, the machine session, the executor, the faults and the unplugging.
class Machine {
 public:
  Machine(fs::path link, const std::vector<Command>& program)
      : link_(std::move(link)), program_(program), session_(Config()) {
    OpenPty();
  }
  ~Machine() {
    if (master_ >= 0) close(master_);
  }

  static MachineConfig Config() {
    MachineConfig c;
    c.machine_id = "pty-machine";
    c.capacity = 256;
    c.link_timeout = 2s;
    return c;
  }

  // Runs until an error is found or `stop` is set (the host has seen every command executed).
  void Run(const std::atomic<bool>& stop) {
    while (!stop && error_.empty()) {
      Poll();
      const TimePoint now = Clock::now();
      if (session_.NextDeadline() <= now) session_.OnTimer(now);
      Execute(now);
      Flush(now);
      MaybeUnplug(now);
      CheckSession(now);
    }
  }

  size_t executed() const { return executed_; }
  int unplugs() const { return unplugs_; }
  const std::string& error() const { return error_; }
  const MachineSession& session() const { return session_; }
  FaultInjector to_machine{11}, to_host{22};

 private:
  void OpenPty() {
    termios raw{};
    cfmakeraw(&raw);
    int slave = -1;
    char name[128];
    ASSERT_EQ(openpty(&master_, &slave, name, &raw, nullptr), 0);
    close(slave);
    // Repoint the name atomically, as udev does for /dev/serial/by-id.
    const fs::path tmp = link_.string() + ".new";
    fs::remove(tmp);
    fs::create_symlink(name, tmp);
    fs::rename(tmp, link_);
  }

  void Poll() {
    pollfd p{master_, POLLIN, 0};
    if (poll(&p, 1, 1) <= 0 || !(p.revents & POLLIN)) return;
    uint8_t buf[4096];
    const ssize_t n = read(master_, buf, sizeof buf);
    if (n <= 0) return;  // the host side is between opens
    std::vector<uint8_t> bytes = to_machine.Apply(std::span(buf, static_cast<size_t>(n)));
    session_.OnBytes(bytes, Clock::now());
  }

  // Records the first broken machine invariant as the run's error.
  void CheckSession(TimePoint now) {
    Status s = session_.CheckInvariants();
    if (!s.ok() && error_.empty()) error_ = s.ToString() + "\n" + session_.DumpDiagnostics(now);
  }

  void Execute(TimePoint now) {
    // A bounded batch per pass, so that the buffer is sometimes non-empty at an unplug.
    for (int k = 0; k < 64 && session_.CanExecute(); ++k) {
      const uint64_t index = session_.exec_next();
      if (index != executed_ || !(session_.Front() == program_[index])) {
        error_ = "executed command " + std::to_string(index) + " when " +
                 std::to_string(executed_) + " was due, or with different contents";
        return;
      }
      session_.PopExecuted(now);
      ++executed_;
    }
  }

  void Flush(TimePoint now) {
    for (;;) {
      std::vector<uint8_t> out;
      session_.TakeOutbox(now, out);
      if (out.empty()) return;
      std::vector<uint8_t> noisy = to_host.Apply(out);
      size_t off = 0;
      while (off < noisy.size()) {
        const ssize_t n = write(master_, noisy.data() + off, noisy.size() - off);
        if (n <= 0) return;  // nobody has the slave open right now: the bytes are lost
        off += static_cast<size_t>(n);
      }
    }
  }

  void MaybeUnplug(TimePoint now) {
    const size_t due = (unplugs_ + 1) * program_.size() / (kDisconnects + 1);
    if (unplugs_ >= kDisconnects || executed_ < due) return;
    close(master_);  // the host's reads fail: the device is gone
    session_.OnTransportDown(now);
    std::this_thread::sleep_for(std::chrono::milliseconds(30));
    OpenPty();
    session_.OnTransportUp(Clock::now());
    ++unplugs_;
  }

  fs::path link_;
  const std::vector<Command>& program_;
  MachineSession session_;
  int master_ = -1;
  size_t executed_ = 0;
  int unplugs_ = 0;
  std::string error_;
};

HostConfig NoisyLineHostConfig() {
  HostConfig c;
  c.heartbeat_interval = 50ms;
  c.link_timeout = 1s;
  c.rto_initial = 50ms;
  c.rto_min = 5ms;
  c.rto_max = 200ms;
  c.hello_min = 10ms;
  c.hello_max = 100ms;
  c.max_frames_in_flight = 8;
  return c;
}

// The first broken host invariant, noted on the I/O thread and read by the test.
class FirstError {
 public:
  void Note(const std::string& error) EXCLUDES(mu_) {
    MutexLock lock(mu_);
    if (first_.empty()) first_ = error;
  }
  std::string Get() EXCLUDES(mu_) {
    MutexLock lock(mu_);
    return first_;
  }

 private:
  Mutex mu_;
  std::string first_ GUARDED_BY(mu_);
};

TEST(PtyIntegration, HundredThousandCommandsThroughNoiseDropsAndUnplugsExactlyOnce) {
  const std::vector<Command> program = MakeProgram(kCommands);
  const fs::path link = fs::temp_directory_path() / ("hwlink_pty_" + std::to_string(getpid()));
  Machine machine(link, program);
  HostSession host(NoisyLineHostConfig());
  std::atomic<uint64_t> host_exec{0};
  std::atomic<uint64_t> link_losses{0};
  FirstError host_invariant_error;  // with the host's diagnostics
  SerialOptions options;
  options.device = link.string();
  options.baud = 250000;
  options.reconnect_min = 5ms;
  options.reconnect_max = 50ms;
  auto transport = SerialTransport::Start(options, host, [&](TimePoint now) {
    Status s = host.CheckInvariants();
    if (!s.ok()) host_invariant_error.Note(s.ToString() + "\n" + host.DumpDiagnostics(now));
    host_exec = host.exec_next();
    link_losses = host.stats().link_losses;
  });
  ASSERT_TRUE(transport) << transport.error().ToString();
  const auto start = Clock::now();
  for (size_t i = 0; i < program.size(); i += 5000) {
    (*transport)->Post([&, i] {
      for (size_t k = i; k < std::min(program.size(), i + 5000); ++k) (void)host.Submit(program[k]);
    });
  }
  std::atomic<bool> stop{false};
  std::thread watcher([&] {
    // Done when the host knows every command was executed; give up after 150 s.
    for (int i = 0; i < 75000 && host_exec < program.size(); ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    stop = true;
  });
  machine.Run(stop);
  stop = true;
  watcher.join();
  ASSERT_TRUE(machine.error().empty()) << machine.error();
  ASSERT_EQ(machine.executed(), program.size());
  const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
  TransportStatus ts = (*transport)->status();
  (*transport)->Stop();
  EXPECT_EQ(host_exec.load(), program.size());
  EXPECT_EQ(machine.unplugs(), kDisconnects);
  EXPECT_EQ(ts.disconnects, static_cast<uint64_t>(kDisconnects));
  EXPECT_EQ(ts.opens, static_cast<uint64_t>(kDisconnects + 1));
  EXPECT_EQ(machine.session().exec_next(), program.size());
  EXPECT_GT(machine.to_machine.flips, 0u);
  EXPECT_GT(machine.to_machine.drops, 0u);
  EXPECT_TRUE(host.CheckInvariants().ok());
  EXPECT_EQ(host_invariant_error.Get(), "");
  EXPECT_TRUE(machine.session().CheckInvariants().ok());
  LinkStats hs = host.stats();
  LinkStats ms = machine.session().stats();
  EXPECT_EQ(ms.overflow_drops, 0u) << "the machine dropped commands for lack of buffer space";
  std::printf(
      "pty run: %zu commands in %.1f s; host->machine %llu bytes (%llu bits flipped, %llu "
      "dropped), machine->host %llu bytes (%llu flipped, %llu dropped); %d unplugs; machine "
      "CRC errors %llu, resyncs %llu; host timeouts %llu, fast retransmits %llu, handshakes "
      "%llu\n",
      program.size(), seconds, static_cast<unsigned long long>(machine.to_machine.bytes),
      static_cast<unsigned long long>(machine.to_machine.flips),
      static_cast<unsigned long long>(machine.to_machine.drops),
      static_cast<unsigned long long>(machine.to_host.bytes),
      static_cast<unsigned long long>(machine.to_host.flips),
      static_cast<unsigned long long>(machine.to_host.drops), machine.unplugs(),
      static_cast<unsigned long long>(ms.crc_errors), static_cast<unsigned long long>(ms.resyncs),
      static_cast<unsigned long long>(hs.timeouts),
      static_cast<unsigned long long>(hs.fast_retransmits),
      static_cast<unsigned long long>(hs.handshakes));
  EXPECT_GE(hs.handshakes, static_cast<uint64_t>(kDisconnects + 1));
  fs::remove(link);
}

}  // namespace
}  // namespace fdm::hwlink
