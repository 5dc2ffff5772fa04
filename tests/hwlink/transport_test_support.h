// Test support of the serial transport tests: an io_context run by threads of the test (as fdmd
// runs its loop), a machine at the master end of a real pty, a program of every command kind,
// the sessions' settings for a pty, and waiting for a condition.
#pragma once

// <utility> first: Boost 1.74's Asio with GCC 12 in C++20 needs it before <boost/asio.hpp>.
#include <utility>

#include <boost/asio.hpp>

#include <dirent.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <functional>
#include <random>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "fdm/hwlink/commands.h"
#include "fdm/hwlink/host_session.h"
#include "fdm/hwlink/machine_session.h"
#include "fdm/hwlink/wire.h"

// GCC 12 reports a false -Wmaybe-uninitialized inside std::variant's move of a Road (its
// vector) when MakeProgram is inlined at -O2; the values are all initialised.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

namespace fdm::hwlink::transport_test {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

// Waits up to `limit` for `pred`.
template <typename Pred>
bool WaitFor(Pred pred, Duration limit = std::chrono::seconds(3)) {
  const auto end = Clock::now() + limit;
  while (Clock::now() < end) {
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return pred();
}

// A deterministic program of every command kind.
inline std::vector<Command> MakeProgram(size_t n, uint32_t seed = 2024) {
  std::mt19937 rng(seed);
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

// A machine with room for 256 commands that gives a silent host up after 2 s.
inline MachineConfig PtyMachineConfig(const std::string& id) {
  MachineConfig c;
  c.machine_id = id;
  c.capacity = 256;
  c.link_timeout = 2s;
  return c;
}

// A host for a fast line (a pty): heartbeats, timeouts and handshake retries in milliseconds.
inline HostConfig FastHostConfig() {
  HostConfig c;
  c.heartbeat_interval = 50ms;
  c.link_timeout = 1s;
  c.rto_initial = 50ms;
  c.rto_min = 10ms;
  c.rto_max = 200ms;
  c.hello_min = 10ms;
  c.hello_max = 100ms;
  return c;
}

// The threads of this process now (/proc/self/task), to show that nothing started one.
inline int ThreadCount() {
  int n = 0;
  if (DIR* d = opendir("/proc/self/task")) {
    while (dirent* e = readdir(d)) n += e->d_name[0] != '.';
    closedir(d);
  }
  return n;
}

// An io_context run by `threads` threads until destroyed; kept running while idle.
// Thread-safety: io() from any thread; the destructor from the thread that made it.
class ContextThreads {
 public:
  explicit ContextThreads(int threads = 1) {
    for (int i = 0; i < threads; ++i) threads_.emplace_back([this] { io_.run(); });
  }
  ~ContextThreads() {
    work_.reset();
    io_.stop();
    for (std::thread& t : threads_) t.join();
  }
  ContextThreads(const ContextThreads&) = delete;
  ContextThreads& operator=(const ContextThreads&) = delete;

  boost::asio::io_context& io() { return io_; }
  // True on a thread running the context (inside one of its handlers).
  bool OnContext() const { return executor_.running_in_this_thread(); }

 private:
  boost::asio::io_context io_;
  boost::asio::executor_work_guard<boost::asio::io_context::executor_type> work_{
      io_.get_executor()};
  const boost::asio::io_context::executor_type executor_ = io_.get_executor();
  std::vector<std::thread> threads_;
};

// A machine at the master end of a pty behind a name (a symlink, repointed atomically as udev
// does for /dev/serial/by-id): a MachineSession, an executor that checks every command against
// the program, optional line faults, and unplugging (the pty closed and its name removed, as a
// USB adapter's node goes, then a new pty behind the same name).
// Thread-safety: the settings are set before Start(); executed(), unplugs(), unplugged(),
// stopped() and RequestUnplug() from any thread; error() and session() once Join() has returned.
class PtyMachine {
 public:
  // What a direction's bytes become on the way (faults); unset, they pass unchanged.
  using Filter = std::function<std::vector<uint8_t>(std::span<const uint8_t>)>;

  PtyMachine(fs::path link, const std::vector<Command>& program, const MachineConfig& config)
      : link_(std::move(link)), program_(program), session_(config) {
    OpenPty();
  }
  ~PtyMachine() {
    Join();
    if (master_ >= 0) close(master_);
    fs::remove(link_);
  }
  PtyMachine(const PtyMachine&) = delete;
  PtyMachine& operator=(const PtyMachine&) = delete;

  Filter to_machine, to_host;
  // Asked after every pass: unplug now? (besides RequestUnplug).
  std::function<bool(const PtyMachine&)> unplug_when;
  Duration unplugged_for = std::chrono::milliseconds(30);
  // Each command takes at least this long to execute (0: as fast as the loop runs).
  Duration per_command{0};

  const fs::path& link() const { return link_; }
  bool ok() const { return master_ >= 0; }

  // Runs the machine on a thread of its own until Join(), an error, or a failed replug.
  void Start() {
    thread_ = std::thread([this] {
      while (!stop_ && error_.empty() && master_ >= 0) Pass();
      ended_ = true;
    });
  }
  void Join() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }

  void RequestUnplug() { unplug_requested_ = true; }
  size_t executed() const { return executed_; }
  int unplugs() const { return unplugs_; }
  bool unplugged() const { return unplugged_; }
  bool stopped() const { return ended_; }  // the thread ended: an error, or Join()
  const std::string& error() const { return error_; }
  const MachineSession& session() const { return session_; }

 private:
  void OpenPty() {
    termios raw{};
    cfmakeraw(&raw);
    int slave = -1;
    char name[128];
    if (openpty(&master_, &slave, name, &raw, nullptr) != 0) {
      ADD_FAILURE() << "openpty: " << std::strerror(errno);
      master_ = -1;
      return;
    }
    close(slave);  // the transport opens it by name
    const fs::path tmp = link_.string() + ".new";
    fs::remove(tmp);
    fs::create_symlink(name, tmp);
    fs::rename(tmp, link_);
  }

  void Pass() {
    Poll();
    const TimePoint now = Clock::now();
    if (session_.NextDeadline() <= now) session_.OnTimer(now);
    Execute(now);
    Flush(now);
    if (unplug_requested_.exchange(false) || (unplug_when && unplug_when(*this))) Unplug(now);
    Status s = session_.CheckInvariants();
    if (!s.ok() && error_.empty()) error_ = s.ToString() + "\n" + session_.DumpDiagnostics(now);
  }

  void Poll() {
    pollfd p{master_, POLLIN, 0};
    if (poll(&p, 1, 1) <= 0) return;
    if (!(p.revents & POLLIN)) {
      // Nobody has the slave open (the host is between opens, or gone): do not spin.
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
      return;
    }
    uint8_t buf[4096];
    const ssize_t n = read(master_, buf, sizeof buf);
    if (n <= 0) return;
    const std::span<const uint8_t> in(buf, static_cast<size_t>(n));
    if (!to_machine) return session_.OnBytes(in, Clock::now());
    std::vector<uint8_t> bytes = to_machine(in);
    session_.OnBytes(bytes, Clock::now());
  }

  void Execute(TimePoint now) {
    // A bounded batch per pass, so that the buffer is sometimes non-empty at an unplug.
    for (int k = 0; k < 64 && session_.CanExecute(); ++k) {
      if (per_command > Duration{0}) {
        if (due_ > now) return;
        due_ = std::max(due_, now - 64 * per_command) + per_command;
      }
      const uint64_t index = session_.exec_next();
      if (index != executed_ || index >= program_.size() ||
          !(session_.Front() == program_[index])) {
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
      if (to_host) out = to_host(out);
      size_t off = 0;
      while (off < out.size()) {
        const ssize_t n = write(master_, out.data() + off, out.size() - off);
        if (n <= 0) return;  // nobody has the slave open right now: the bytes are lost
        off += static_cast<size_t>(n);
      }
    }
  }

  void Unplug(TimePoint now) {
    close(master_);  // the host's reads fail: the device is gone
    master_ = -1;
    fs::remove(link_);
    unplugged_ = true;
    session_.OnTransportDown(now);
    std::this_thread::sleep_for(unplugged_for);
    OpenPty();
    session_.OnTransportUp(Clock::now());
    ++unplugs_;
    unplugged_ = false;
  }

  fs::path link_;
  const std::vector<Command>& program_;
  MachineSession session_;
  int master_ = -1;
  TimePoint due_{};
  std::string error_;
  std::thread thread_;
  std::atomic<bool> stop_{false}, unplug_requested_{false}, unplugged_{false}, ended_{false};
  std::atomic<size_t> executed_{0};
  std::atomic<int> unplugs_{0};
};

}  // namespace fdm::hwlink::transport_test
