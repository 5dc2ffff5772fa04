// Test support of the fdm-sim serve tests: a small program and a host as fdmd runs one, a
// HostSession on a SerialTransport, whose events are collected on its I/O thread.
#pragma once

#include <gtest/gtest.h>

#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "fdm/common/thread_annotations.h"
#include "fdm/hwlink/host_session.h"
#include "fdm/hwlink/serial_transport.h"

// GCC 12 reports a false -Wmaybe-uninitialized inside std::variant's copy of a Road (its
// vector) when the program builders are inlined at -O2.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

namespace fdm::sim::testing {

using namespace std::chrono_literals;
using hwlink::Command;
using hwlink::HostEvent;

// A small build: home, heat (waited for), `layers` layers of `roads` roads each, end.
inline std::vector<Command> MakeProgram(int layers, int roads) {
  std::vector<Command> p;
  p.push_back(hwlink::Home{});
  p.push_back(hwlink::SetTemperature{hwlink::Heater::kChamber, 700, false});
  p.push_back(hwlink::SetTemperature{hwlink::Heater::kLiquefier, 2700, true});
  for (int l = 0; l < layers; ++l) {
    p.push_back(hwlink::ZStep{static_cast<uint32_t>(254 * (l + 1)), 254});
    for (int r = 0; r < roads; ++r) {
      const int32_t y = 20000 + 600 * r;
      p.push_back(hwlink::Travel{{20000, y}, 2000});
      p.push_back(hwlink::Road{600, 3000, {{40000, y}, {40000 + 300 * (r % 3), y + 300}}});
    }
  }
  p.push_back(hwlink::End{});
  return p;
}

// A host as fdmd runs one: HostSession on a SerialTransport, events collected on its I/O thread.
class Host {
 public:
  explicit Host(const std::string& device) {
    hwlink::HostConfig c;
    c.heartbeat_interval = 50ms;
    c.link_timeout = 400ms;
    c.rto_initial = 50ms;
    c.rto_min = 10ms;
    c.rto_max = 200ms;
    c.hello_min = 10ms;
    c.hello_max = 100ms;
    session_ = std::make_unique<hwlink::HostSession>(c);
    hwlink::SerialOptions o;
    o.device = device;
    o.baud = 250000;
    o.reconnect_min = 10ms;
    o.reconnect_max = 50ms;
    auto t = hwlink::SerialTransport::Start(o, *session_, [this](hwlink::TimePoint) {
      MutexLock lock(mu_);
      for (HostEvent& e : session_->TakeEvents()) events_.push_back(std::move(e));
      exec_next_ = session_->exec_next();
      state_ = session_->state();
      stats_ = session_->stats();
      machine_ = session_->machine();
    });
    EXPECT_TRUE(t) << t.error().ToString();
    if (t) transport_ = std::move(*t);
  }
  ~Host() {
    if (transport_) transport_->Stop();
  }
  bool ok() const { return transport_ != nullptr; }

  void Submit(const std::vector<Command>& program, size_t from, size_t to) {
    transport_->Post([this, &program, from, to] {
      for (size_t i = from; i < to; ++i) {
        Result<uint64_t> r = session_->Submit(program[i]);
        EXPECT_TRUE(r) << r.error().ToString();
      }
    });
  }
  void Urgent(hwlink::UrgentOp op) {
    transport_->Post([this, op] { EXPECT_TRUE(session_->SendUrgent(op).ok()); });
  }

  // Waits until `done` holds (checked with the host's state locked); false after `timeout`.
  bool WaitFor(const std::function<bool(Host&)>& done, hwlink::Duration timeout = 10s) {
    const auto end = hwlink::Clock::now() + timeout;
    while (hwlink::Clock::now() < end) {
      {
        MutexLock lock(mu_);
        if (done(*this)) return true;
      }
      std::this_thread::sleep_for(2ms);
    }
    return false;
  }
  uint64_t exec_next() EXCLUDES(mu_) {
    MutexLock lock(mu_);
    return exec_next_;
  }
  std::vector<HostEvent> events() EXCLUDES(mu_) {
    MutexLock lock(mu_);
    return events_;
  }
  hwlink::LinkStats stats() EXCLUDES(mu_) {
    MutexLock lock(mu_);
    return stats_;
  }
  hwlink::TransportStatus transport_status() { return transport_->status(); }

  // For WaitFor's predicates (the lock is held).
  uint64_t exec_next_locked() NO_THREAD_SAFETY_ANALYSIS { return exec_next_; }
  hwlink::HostState state_locked() NO_THREAD_SAFETY_ANALYSIS { return state_; }
  const std::vector<HostEvent>& events_locked() NO_THREAD_SAFETY_ANALYSIS { return events_; }
  bool has_event_locked(HostEvent::Kind k) NO_THREAD_SAFETY_ANALYSIS {
    for (const HostEvent& e : events_) {
      if (e.kind == k) return true;
    }
    return false;
  }

 private:
  std::unique_ptr<hwlink::HostSession> session_;
  std::unique_ptr<hwlink::SerialTransport> transport_;
  Mutex mu_;
  std::vector<HostEvent> events_ GUARDED_BY(mu_);
  uint64_t exec_next_ GUARDED_BY(mu_) = 0;
  hwlink::HostState state_ GUARDED_BY(mu_) = hwlink::HostState::kHandshaking;
  hwlink::LinkStats stats_ GUARDED_BY(mu_);
  hwlink::HelloReply machine_ GUARDED_BY(mu_);
};

}  // namespace fdm::sim::testing
