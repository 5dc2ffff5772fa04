// The whole link over a real pty: a HostSession on a SerialTransport at one end, a
// MachineSession on a thread at the other, and between them a fault injector that flips bits
// (bit error rate 1e-4), drops 1 % of the bytes both ways, and five times pulls the cable (the
// pty is closed, a new one appears behind the same name, and the transport must reopen it).
// 100,000 commands must be executed exactly once, in order. The pty ignores the baud rate, so
// the run is not paced; the faults are drawn from a seeded generator.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <random>

#include "fdm/common/thread_annotations.h"
#include "fdm/hwlink/host_session.h"
#include "fdm/hwlink/machine_session.h"
#include "fdm/hwlink/serial_transport.h"
#include "transport_test_support.h"

namespace fdm::hwlink {
namespace {

using namespace std::chrono_literals;

namespace fs = std::filesystem;

constexpr size_t kCommands = 100000;
constexpr int kDisconnects = 5;
constexpr double kBitErrorRate = 1e-4;
constexpr double kDropRate = 0.01;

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

HostConfig NoisyLineHostConfig() {
  HostConfig c = transport_test::FastHostConfig();
  c.rto_min = 5ms;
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
  const std::vector<Command> program = transport_test::MakeProgram(kCommands);
  const fs::path link = fs::temp_directory_path() / ("hwlink_pty_" + std::to_string(getpid()));
  transport_test::PtyMachine machine(link, program,
                                     transport_test::PtyMachineConfig("pty-machine"));
  ASSERT_TRUE(machine.ok());
  FaultInjector to_machine(11), to_host(22);
  machine.to_machine = [&](std::span<const uint8_t> in) { return to_machine.Apply(in); };
  machine.to_host = [&](std::span<const uint8_t> in) { return to_host.Apply(in); };
  machine.unplug_when = [&](const transport_test::PtyMachine& m) {
    const size_t due = (m.unplugs() + 1) * program.size() / (kDisconnects + 1);
    return m.unplugs() < kDisconnects && m.executed() >= due;
  };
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
  machine.Start();
  // Done when the host knows every command was executed, or the machine broke; 150 s at most.
  transport_test::WaitFor([&] { return host_exec == program.size() || machine.stopped(); }, 150s);
  machine.Join();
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
  EXPECT_GT(to_machine.flips, 0u);
  EXPECT_GT(to_machine.drops, 0u);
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
      program.size(), seconds, static_cast<unsigned long long>(to_machine.bytes),
      static_cast<unsigned long long>(to_machine.flips),
      static_cast<unsigned long long>(to_machine.drops),
      static_cast<unsigned long long>(to_host.bytes),
      static_cast<unsigned long long>(to_host.flips),
      static_cast<unsigned long long>(to_host.drops), machine.unplugs(),
      static_cast<unsigned long long>(ms.crc_errors), static_cast<unsigned long long>(ms.resyncs),
      static_cast<unsigned long long>(hs.timeouts),
      static_cast<unsigned long long>(hs.fast_retransmits),
      static_cast<unsigned long long>(hs.handshakes));
  EXPECT_GE(hs.handshakes, static_cast<uint64_t>(kDisconnects + 1));
}

}  // namespace
}  // namespace fdm::hwlink
