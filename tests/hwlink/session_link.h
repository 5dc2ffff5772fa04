// The host and machine sessions wired back to back through per-frame filters that can drop,
// corrupt, duplicate, reorder or inject bytes; time is a fake clock and both sides' invariants
// are checked after every exchange. Shared by the session tests.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <random>
#include <utility>
#include <vector>

#include "fdm/hwlink/host_session.h"
#include "fdm/hwlink/machine_session.h"

namespace fdm::hwlink::link_test {

using namespace std::chrono_literals;

using Frame = std::vector<uint8_t>;

// Splits a session's output (whole, valid frames) into frames: each starts at a sync byte, and
// sync bytes are escaped inside frames.
inline std::vector<Frame> SplitFrames(const std::vector<uint8_t>& bytes) {
  std::vector<Frame> frames;
  for (uint8_t b : bytes) {
    if (b == kSync) frames.emplace_back();
    frames.back().push_back(b);
  }
  return frames;
}

// The type byte (never escaped: every type is below 0x7D or above 0x7E).
inline FrameType TypeOf(const Frame& f) {
  return static_cast<FrameType>(f[1] == kEscape ? f[3] : f[2]);
}

// Flips a bit in the middle of a frame without creating or destroying a sync or escape byte.
inline void Corrupt(Frame& f) {
  for (size_t i = f.size() / 2; i < f.size(); ++i) {
    if (f[i] == kEscape || f[i - 1] == kEscape) continue;
    for (uint8_t mask : {0x01, 0x02, 0x04, 0x08}) {
      const uint8_t v = f[i] ^ mask;
      if (v != kSync && v != kEscape) {
        f[i] = v;
        return;
      }
    }
  }
}

inline HostConfig TestHostConfig() {
  HostConfig c;
  c.heartbeat_interval = 100ms;
  c.link_timeout = 1s;
  c.rto_initial = 50ms;
  c.rto_min = 10ms;
  c.rto_max = 400ms;
  c.hello_min = 20ms;
  c.hello_max = 200ms;
  return c;
}

inline MachineConfig TestMachineConfig(uint16_t capacity = 32) {
  MachineConfig c;
  c.machine_id = "test-machine";
  c.capacity = capacity;
  c.link_timeout = 1s;
  return c;
}

// A small program: a mix of every command kind, deterministic.
inline std::vector<Command> Program(size_t n, uint32_t seed = 7) {
  std::mt19937 rng(seed);
  std::vector<Command> p;
  for (size_t i = 0; i < n; ++i) {
    switch (rng() % 5) {
      case 0:
        p.push_back(Travel{{static_cast<int32_t>(rng() % 250000), 5000}, 1200});
        break;
      case 1:
        p.push_back(ZStep{static_cast<uint32_t>(i * 127), 127});
        break;
      case 2:
        p.push_back(Dwell{static_cast<uint32_t>(rng() % 1000)});
        break;
      default:
        p.push_back(Road{400, 1800, {{static_cast<int32_t>(rng() % 250000), 1000}, {3, 4}}});
    }
  }
  return p;
}

// The host and the machine, back to back, with per-frame filters.
class Link {
 public:
  explicit Link(HostConfig hc = TestHostConfig(), MachineConfig mc = TestMachineConfig())
      : host(hc), machine(mc) {}

  // Each filter gets every frame; it may edit it, return extra frames, or drop it (empty).
  using Filter = std::function<std::vector<Frame>(Frame)>;

  // Exchanges bytes until neither side has anything to send.
  void Pump() {
    for (int round = 0; round < 10000; ++round) {
      std::vector<uint8_t> h, m;
      host.TakeOutbox(now, h);
      Deliver(h, to_machine, machine, frames_to_machine);
      if (auto_execute) ExecuteAll();
      machine.TakeOutbox(now, m);
      Deliver(m, to_host, host, frames_to_host);
      CheckBoth();
      if (h.empty() && m.empty()) return;
    }
    ADD_FAILURE() << "the link never went quiet";
  }

  // Advances the clock by `d`, fires due timers, exchanges.
  void Tick(Duration d) {
    now += d;
    if (host.NextDeadline() <= now) host.OnTimer(now);
    if (machine.NextDeadline() <= now) machine.OnTimer(now);
    Pump();
  }

  // Ticks in `step`s for `total`.
  void Run(Duration total, Duration step = 1ms) {
    for (Duration t{0}; t < total; t += step) Tick(step);
  }

  void Connect() {
    Pump();
    ASSERT_EQ(host.state(), HostState::kConnected);
  }

  // Submits `program` (all of it).
  void Submit(const std::vector<Command>& program) {
    for (const Command& c : program) ASSERT_TRUE(host.Submit(c));
  }

  // Runs until the machine has executed `n` commands or `limit` passes.
  void RunUntilExecuted(size_t n, Duration limit = 30s) {
    for (Duration t{0}; t < limit && executed.size() < n; t += 1ms) Tick(1ms);
  }

  // Submits `program`, runs until the machine has executed all of it, and checks the executed
  // log against it (from index `first`).
  void StreamAndExpectExecuted(const std::vector<Command>& program, uint64_t first = 0) {
    Submit(program);
    RunUntilExecuted(program.size());
    ExpectExecuted(program, first);
  }

  void ExecuteAll() {
    while (machine.CanExecute()) {
      executed.push_back({machine.exec_next(), machine.Front()});
      machine.PopExecuted(now);
    }
  }

  void CheckBoth() {
    Status h = host.CheckInvariants(), m = machine.CheckInvariants();
    ASSERT_TRUE(h.ok()) << h.ToString();
    ASSERT_TRUE(m.ok()) << m.ToString();
  }

  // The executed log equals `program` from `first` on, each index once, in order.
  void ExpectExecuted(const std::vector<Command>& program, uint64_t first = 0) {
    ASSERT_EQ(executed.size(), program.size());
    for (size_t i = 0; i < program.size(); ++i) {
      ASSERT_EQ(executed[i].first, first + i);
      ASSERT_EQ(executed[i].second, program[i]) << "command " << i;
    }
  }

  std::vector<HostEvent> HostEvents(HostEvent::Kind kind) {
    std::vector<HostEvent> all = host.TakeEvents(), out;
    for (HostEvent& e : all) {
      if (e.kind == kind) out.push_back(std::move(e));
    }
    return out;
  }

  HostSession host;
  MachineSession machine;
  TimePoint now{std::chrono::hours(1)};
  Filter to_machine, to_host;
  bool auto_execute = true;
  std::vector<std::pair<uint64_t, Command>> executed;
  std::vector<Frame> frames_to_machine, frames_to_host;  // as delivered

 private:
  void Deliver(const std::vector<uint8_t>& bytes, const Filter& filter, LinkEndpoint& to,
               std::vector<Frame>& log) {
    for (Frame& f : SplitFrames(bytes)) {
      std::vector<Frame> out = filter ? filter(f) : std::vector<Frame>{f};
      for (const Frame& g : out) {
        to.OnBytes(g, now);
        log.push_back(g);
      }
    }
  }
};

// A filter that drops each frame of `type` for which `drop()` is true and passes all others.
inline Link::Filter Dropping(FrameType type, std::function<bool()> drop) {
  return [type, drop = std::move(drop)](Frame f) -> std::vector<Frame> {
    if (TypeOf(f) == type && drop()) return {};
    return {f};
  };
}

// A filter that passes nothing while `cut` is true (the cable pulled) and everything otherwise.
inline Link::Filter CutWhile(const bool& cut) {
  return [&cut](Frame f) -> std::vector<Frame> {
    if (cut) return {};
    return {f};
  };
}

inline size_t Count(const std::vector<Frame>& frames, FrameType type) {
  return static_cast<size_t>(std::count_if(frames.begin(), frames.end(),
                                           [type](const Frame& f) { return TypeOf(f) == type; }));
}

}  // namespace fdm::hwlink::link_test
