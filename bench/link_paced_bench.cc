// The machine link end to end on a paced virtual serial line, against the way G-code hosts
// stream (ASCII lines with a line number and checksum, each waiting for "ok"). Both run through
// the same VirtualWire pair: 10 bits a byte at the baud rate plus a fixed delivery latency (a
// USB adapter's polling interval), in virtual time, so the run is fast and deterministic.
//
// For each baud rate and latency: commands per second with a machine that executes instantly
// (the line is the limit), the payload share of the host's wire bytes, and, with a machine that
// executes at 80 % of the link's measured rate, the lowest buffer fill while the program is
// still arriving. Then, at each baud rate, the same program on a noisy line (bit error rate
// 1e-4 and 1 % of bytes dropped, both ways) beside the clean line: commands per second, command
// transmissions per command, DATA frames, timeouts and loss-driven resends; and the noisy line
// again with the host's window at its earlier 8 frames and with the payload floor at its
// earlier 32 bytes, to show what each choice is worth. Prints PASS/FAIL for each target; exits 1
// if one fails.
//
// Usage: link_paced_bench [--commands N]
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <random>
#include <string>
#include <vector>

#include "fdm/hwlink/commands.h"
#include "fdm/hwlink/host_session.h"
#include "fdm/hwlink/machine_session.h"
#include "fdm/hwlink/virtual_wire.h"

namespace {

using namespace fdm::hwlink;
using std::chrono::duration;
using std::chrono::duration_cast;

constexpr uint16_t kBufferCommands = 64;  // the machine's queue, both protocols
constexpr double kLayerMm = 0.254;
constexpr double kFilamentAreaMm2 = 2.405;  // 1.75 mm filament

// Dense short segments, the case where G-code streaming stutters: per layer a z step, a travel
// and 400 one-segment roads of 0.3 to 1.5 mm.
std::vector<Command> MakeProgram(size_t n) {
  std::mt19937 rng(17);
  std::vector<Command> p = {Home{}, SetTemperature{Heater::kLiquefier, 2700, true}};
  int32_t x = 100000, y = 100000;
  uint32_t z = 0;
  while (p.size() < n) {
    z += 254;
    p.push_back(ZStep{z, 254});
    p.push_back(Travel{{x, y}, 1500});
    for (int k = 0; k < 400 && p.size() < n; ++k) {
      const double a = (rng() % 3600) * M_PI / 1800, len = 300 + rng() % 1200;
      x = std::clamp<int32_t>(x + static_cast<int32_t>(len * std::cos(a)), 0, 250000);
      y = std::clamp<int32_t>(y + static_cast<int32_t>(len * std::sin(a)), 0, 250000);
      p.push_back(Road{400, 1800, {{x, y}}});
    }
  }
  p.resize(n - 1);
  p.push_back(End{});
  return p;
}

// The G-code a host would stream for a command (relative extrusion).
std::string GCode(const Command& c, double& gx, double& gy) {
  if (const Road* r = std::get_if<Road>(&c)) {
    const double nx = r->points.back().x / 1000.0, ny = r->points.back().y / 1000.0;
    const double e =
        std::hypot(nx - gx, ny - gy) * r->width_um / 1000.0 * kLayerMm / kFilamentAreaMm2;
    gx = nx;
    gy = ny;
    return fmt::format("G1 X{:.3f} Y{:.3f} E{:.5f}", nx, ny, e);
  }
  if (const Travel* t = std::get_if<Travel>(&c)) {
    gx = t->to.x / 1000.0;
    gy = t->to.y / 1000.0;
    return fmt::format("G0 X{:.3f} Y{:.3f} F{}", gx, gy, t->speed_dmm_s * 6);
  }
  if (const ZStep* z = std::get_if<ZStep>(&c)) return fmt::format("G1 Z{:.3f}", z->z_um / 1000.0);
  if (const SetTemperature* s = std::get_if<SetTemperature>(&c)) {
    return fmt::format("M{} S{}", s->wait ? 109 : 104, s->target_decidegrees / 10);
  }
  if (const Dwell* d = std::get_if<Dwell>(&c)) return fmt::format("G4 P{}", d->ms);
  return std::holds_alternative<Home>(c) ? "G28" : "M84";
}

struct Measure {
  double commands_per_s = 0;
  double sends_per_command = 0;  // command transmissions (first and resent) per command
  double payload_share = 0;
  size_t lowest_fill = SIZE_MAX;  // commands waiting when an execution ended, program arriving
  size_t stalls = 0;              // times the executor waited for a command that was not there
  uint64_t host_bytes = 0, machine_bytes = 0;
  double seconds = 0;
  LinkStats host_stats;  // the binary protocol's host counters
};

// The executor of both machines: one command at a time, `exec_time` each, noting the fill.
struct Executor {
  Duration exec_time{0};
  bool busy = false;
  TimePoint done{};
  size_t executed = 0;
  bool started = false;
  bool waiting = false;
  TimePoint first{}, last{};

  // Ends the running command if due; returns true if one ended.
  bool Finish(TimePoint now) {
    if (!busy || now < done) return false;
    busy = false;
    ++executed;
    last = now;
    return true;
  }
  // Starts the next command when one is there; counts a stall when none is but more will come.
  void Start(TimePoint now, bool available, bool more_coming) {
    if (busy) return;
    if (!available) {
      if (started && more_coming && !waiting) waiting = true;
      return;
    }
    if (!started) first = now;
    started = true;
    busy = true;
    done = now + exec_time;
  }
  TimePoint Next() const { return busy ? done : kNever; }
};

// Fills in the rates and shares of a finished run of `n` commands carrying `payload` bytes.
void Conclude(Measure& m, const Executor& ex, size_t n, uint64_t payload, const VirtualWire& h2m,
              const VirtualWire& m2h) {
  m.seconds = duration<double>(ex.last - ex.first).count();
  m.commands_per_s = static_cast<double>(n) / std::max(m.seconds, 1e-9);
  m.host_bytes = h2m.bytes_sent();
  m.machine_bytes = m2h.bytes_sent();
  m.payload_share = static_cast<double>(payload) / static_cast<double>(m.host_bytes);
}

// Picks the earliest of the candidate times that lie after `now`.
TimePoint Earliest(TimePoint now, std::initializer_list<TimePoint> times) {
  TimePoint t = kNever;
  for (TimePoint c : times) {
    if (c > now) t = std::min(t, c);
  }
  return t;
}

// A noisy line at the receiving end of a wire: every bit flips with probability `ber`, and a
// byte is lost with probability `drop` (it still took its time on the line).
struct Noise {
  double ber = 0;
  double drop = 0;
  std::mt19937_64 rng{99};

  void Apply(std::vector<uint8_t>& bytes) {
    if (ber == 0 && drop == 0) return;
    std::bernoulli_distribution lost(drop), flip(ber);
    size_t out = 0;
    for (uint8_t b : bytes) {
      if (lost(rng)) continue;
      for (int bit = 0; bit < 8; ++bit) b ^= flip(rng) ? (1u << bit) : 0u;
      bytes[out++] = b;
    }
    bytes.resize(out);
  }
};

// The binary protocol: HostSession and MachineSession over the virtual wire, with `noise` on
// both directions.
Measure RunBinary(const std::vector<Command>& program, uint32_t baud, Duration latency,
                  Duration exec_time, Noise noise = {}, const HostConfig& hc = {}) {
  HostSession host(hc);
  MachineConfig mc;
  mc.capacity = kBufferCommands;
  MachineSession machine(mc);
  VirtualWire h2m(baud, latency), m2h(baud, latency);
  uint64_t payload = 0;
  std::vector<uint8_t> enc;
  for (const Command& c : program) {
    enc.clear();
    (void)EncodeCommand(c, enc);
    payload += enc.size();
    (void)host.Submit(c);
  }
  Executor ex;
  ex.exec_time = exec_time;
  Measure m;
  TimePoint now{};
  const uint64_t n = program.size();
  std::vector<uint8_t> buf;
  while (ex.executed < n && now < TimePoint{} + std::chrono::hours(1)) {
    buf.clear();
    h2m.Deliver(now, buf);
    noise.Apply(buf);
    if (!buf.empty()) machine.OnBytes(buf, now);
    buf.clear();
    m2h.Deliver(now, buf);
    noise.Apply(buf);
    if (!buf.empty()) host.OnBytes(buf, now);
    if (host.NextDeadline() <= now) host.OnTimer(now);
    if (machine.NextDeadline() <= now) machine.OnTimer(now);
    for (;;) {
      if (ex.Finish(now)) {
        machine.PopExecuted(now);
        if (machine.recv_next() < n) m.lowest_fill = std::min(m.lowest_fill, machine.queued());
      }
      const bool was_waiting = ex.waiting;
      ex.Start(now, machine.CanExecute(), machine.recv_next() < n);
      if (ex.waiting && !was_waiting) ++m.stalls;
      if (ex.busy) ex.waiting = false;
      if (!ex.busy || ex.done > now) break;
    }
    if (h2m.Idle(now)) {
      buf.clear();
      host.TakeOutbox(now, buf);
      h2m.Send(buf, now);
    }
    if (m2h.Idle(now)) {
      buf.clear();
      machine.TakeOutbox(now, buf);
      m2h.Send(buf, now);
    }
    TimePoint next =
        Earliest(now, {h2m.NextArrival(), m2h.NextArrival(), host.NextDeadline(),
                       machine.NextDeadline(), ex.Next(), h2m.busy_until(), m2h.busy_until()});
    now = next == kNever ? now + std::chrono::microseconds(10) : next;
  }
  Conclude(m, ex, n, payload, h2m, m2h);
  const LinkStats s = host.stats();
  m.host_stats = s;
  m.sends_per_command =
      static_cast<double>(s.commands_tx + s.retransmitted_commands) / static_cast<double>(n);
  return m;
}

// The baseline: "N<n> <gcode>*<checksum>\n", one line in flight, the next after "ok\n". The
// firmware answers "ok" as soon as the line is queued, or when a slot frees if the queue is full
// (Marlin's way).
Measure RunAscii(const std::vector<Command>& program, uint32_t baud, Duration latency,
                 Duration exec_time) {
  std::vector<std::string> lines;
  uint64_t payload = 0;
  double gx = 0, gy = 0;
  for (size_t i = 0; i < program.size(); ++i) {
    const std::string g = GCode(program[i], gx, gy);
    payload += g.size() + 1;  // the command and its newline
    std::string line = "N" + std::to_string(i + 1) + " " + g;
    uint8_t cs = 0;
    for (char ch : line) cs ^= static_cast<uint8_t>(ch);
    lines.push_back(line + "*" + std::to_string(cs) + "\n");
  }
  VirtualWire h2m(baud, latency), m2h(baud, latency);
  Executor ex;
  ex.exec_time = exec_time;
  Measure m;
  TimePoint now{};
  size_t next_line = 0, received = 0, oks_owed = 0;
  bool host_may_send = true;
  std::string host_rx, machine_rx;
  size_t queued = 0;
  const size_t n = program.size();
  std::vector<uint8_t> buf;
  const std::string ok = "ok\n";
  while (ex.executed < n && now < TimePoint{} + std::chrono::hours(1)) {
    buf.clear();
    h2m.Deliver(now, buf);
    machine_rx.append(buf.begin(), buf.end());
    for (size_t nl; (nl = machine_rx.find('\n')) != std::string::npos;) {
      machine_rx.erase(0, nl + 1);  // checksum and line number are right: the line is clean
      ++received;
      ++queued;
      ++oks_owed;
    }
    buf.clear();
    m2h.Deliver(now, buf);
    host_rx.append(buf.begin(), buf.end());
    for (size_t nl; (nl = host_rx.find('\n')) != std::string::npos;) {
      host_rx.erase(0, nl + 1);
      host_may_send = true;
    }
    for (;;) {
      if (ex.Finish(now)) {
        --queued;
        if (received < n) m.lowest_fill = std::min(m.lowest_fill, queued);
      }
      const bool was_waiting = ex.waiting;
      ex.Start(now, queued > 0, received < n);
      if (ex.waiting && !was_waiting) ++m.stalls;
      if (ex.busy) ex.waiting = false;
      if (!ex.busy || ex.done > now) break;
    }
    // "ok" once the line has a slot (the one being executed has left the queue).
    const size_t waiting_in_queue = queued - (ex.busy ? 1 : 0);
    if (oks_owed > 0 && waiting_in_queue <= kBufferCommands && m2h.Idle(now)) {
      m2h.Send(std::span(reinterpret_cast<const uint8_t*>(ok.data()), ok.size()), now);
      --oks_owed;
    }
    if (host_may_send && next_line < n && h2m.Idle(now)) {
      const std::string& l = lines[next_line++];
      h2m.Send(std::span(reinterpret_cast<const uint8_t*>(l.data()), l.size()), now);
      host_may_send = false;
    }
    TimePoint next = Earliest(
        now, {h2m.NextArrival(), m2h.NextArrival(), ex.Next(), h2m.busy_until(), m2h.busy_until()});
    now = next == kNever ? now + std::chrono::microseconds(10) : next;
  }
  Conclude(m, ex, n, payload, h2m, m2h);
  return m;
}

std::string Fill(size_t f) { return f == SIZE_MAX ? "-" : std::to_string(f); }

int failures = 0;

void Target(bool ok, const std::string& what) {
  std::printf("  %s  %s\n", ok ? "PASS" : "FAIL", what.c_str());
  failures += ok ? 0 : 1;
}

// One baud rate and latency: both protocols, fast machine and 80 %-loaded machine.
void RunCase(const std::vector<Command>& program, uint32_t baud, Duration latency) {
  const double lat_ms = duration<double, std::milli>(latency).count();
  std::printf("\n%u baud, %.1f ms delivery latency each way, %zu commands, %u-command buffer\n",
              baud, lat_ms, program.size(), kBufferCommands);
  const Measure bin = RunBinary(program, baud, latency, Duration{0});
  const Measure asc = RunAscii(program, baud, latency, Duration{0});
  // The program's demand: 80 % of what this link can carry.
  const Duration exec = duration_cast<Duration>(duration<double>(1.0 / (0.8 * bin.commands_per_s)));
  const Measure bin80 = RunBinary(program, baud, latency, exec);
  const Measure asc80 = RunAscii(program, baud, latency, exec);
  std::printf("  %-8s %12s %14s %12s %12s %20s %8s\n", "protocol", "commands/s", "payload share",
              "host bytes", "mach bytes", "lowest fill at 80%", "stalls");
  std::printf("  %-8s %12.0f %13.1f%% %12llu %12llu %20s %8zu\n", "binary", bin.commands_per_s,
              100 * bin.payload_share, static_cast<unsigned long long>(bin.host_bytes),
              static_cast<unsigned long long>(bin.machine_bytes), Fill(bin80.lowest_fill).c_str(),
              bin80.stalls);
  std::printf("  %-8s %12.0f %13.1f%% %12llu %12llu %20s %8zu\n", "ascii", asc.commands_per_s,
              100 * asc.payload_share, static_cast<unsigned long long>(asc.host_bytes),
              static_cast<unsigned long long>(asc.machine_bytes), Fill(asc80.lowest_fill).c_str(),
              asc80.stalls);
  Target(bin.payload_share >= 0.85,
         fmt::format("payload share {:.1f}% >= 85%", 100 * bin.payload_share));
  Target(bin.commands_per_s >= 3 * asc.commands_per_s,
         fmt::format("commands/s {:.0f} >= 3 x baseline {:.0f} ({:.1f}x)", bin.commands_per_s,
                     asc.commands_per_s, bin.commands_per_s / asc.commands_per_s));
  Target(
      bin80.stalls == 0 && bin80.lowest_fill > 0 && bin80.lowest_fill != SIZE_MAX,
      fmt::format("buffer never empty at 80% load ({:.0f} commands/s): lowest fill {}, {} stalls",
                  0.8 * bin.commands_per_s, Fill(bin80.lowest_fill), bin80.stalls));
  std::printf(
      "  (at 80%% load the binary link kept payload share %.1f%%; the baseline "
      "delivered %.0f commands/s with %zu stalls)\n",
      100 * bin80.payload_share, bin80.seconds > 0 ? asc80.commands_per_s : 0.0, asc80.stalls);
}

}  // namespace

// The noisy line beside the clean one: 1e-4 bit error rate and 1 % of bytes dropped, both
// ways. Target: at least half the clean rate.
void RunNoisyCase(const std::vector<Command>& program, uint32_t baud) {
  std::printf("\n%u baud, noisy line (bit error rate 1e-4, 1%% of bytes dropped, both ways)\n",
              baud);
  const Measure clean = RunBinary(program, baud, Duration{0}, Duration{0});
  const Noise noise{1e-4, 0.01, std::mt19937_64{99}};
  const Measure noisy = RunBinary(program, baud, Duration{0}, Duration{0}, noise);
  // The same noisy line with one choice of the host set back to its earlier value.
  HostConfig window8, floor32;
  window8.max_frames_in_flight = 8;
  floor32.min_payload = 32;
  const Measure noisy_w8 = RunBinary(program, baud, Duration{0}, Duration{0}, noise, window8);
  const Measure noisy_f32 = RunBinary(program, baud, Duration{0}, Duration{0}, noise, floor32);
  std::printf("  %-24s %12s %10s %18s %12s %12s %10s %10s\n", "line", "commands/s", "seconds",
              "sends per command", "host bytes", "DATA frames", "timeouts", "fast resends");
  for (const auto& [name, m] : {std::pair{"clean", clean}, std::pair{"noisy", noisy},
                                std::pair{"noisy, 8-frame window", noisy_w8},
                                std::pair{"noisy, 32-byte floor", noisy_f32}}) {
    const LinkStats& s = m.host_stats;
    std::printf("  %-24s %12.0f %10.2f %18.2f %12llu %12llu %10llu %10llu\n", name,
                m.commands_per_s, m.seconds, m.sends_per_command,
                static_cast<unsigned long long>(m.host_bytes),
                static_cast<unsigned long long>(s.data_frames_tx),
                static_cast<unsigned long long>(s.timeouts),
                static_cast<unsigned long long>(s.fast_retransmits));
  }
  Target(2 * noisy.commands_per_s >= clean.commands_per_s,
         fmt::format("noisy {:.0f} commands/s >= half of clean {:.0f} ({:.2f}x slower)",
                     noisy.commands_per_s, clean.commands_per_s,
                     clean.commands_per_s / std::max(noisy.commands_per_s, 1e-9)));
}

int main(int argc, char** argv) {
  size_t n = 20000;
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::strcmp(argv[i], "--commands") == 0) n = std::strtoul(argv[i + 1], nullptr, 10);
  }
  if (n < 100) {
    std::fprintf(stderr, "link_paced_bench: --commands must be at least 100\n");
    return 64;
  }
  const std::vector<Command> program = MakeProgram(n);
  for (uint32_t baud : {115200u, 250000u}) {
    for (Duration latency : {Duration{0}, Duration{std::chrono::milliseconds(1)}}) {
      RunCase(program, baud, latency);
    }
  }
  for (uint32_t baud : {115200u, 250000u}) RunNoisyCase(program, baud);
  std::printf("\n%s: %d target(s) failed\n", failures ? "FAIL" : "PASS", failures);
  return failures ? 1 : 0;
}
