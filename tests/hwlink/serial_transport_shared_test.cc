// Several SerialTransports on one io_context (shared mode), as fdmd runs every machine link on
// its one loop: each link a HostSession streaming a program to a MachineSession at the other
// end of its own real pty. The links stream concurrently on one thread (and on two, each link
// still serialised); a device vanishes and returns while another link keeps streaming; a link
// is stopped from another thread, from a handler on the context, from its own callback, and
// destroyed, while the context runs on for the others; and Stop needs no running context.
#include "fdm/hwlink/serial_transport.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "fdm/hwlink/host_session.h"
#include "fdm/hwlink/machine_session.h"
#include "transport_test_support.h"

namespace fdm::hwlink {
namespace {

using namespace std::chrono_literals;
using transport_test::ContextThreads;
using transport_test::FastHostConfig;
using transport_test::MakeProgram;
using transport_test::PtyMachine;
using transport_test::PtyMachineConfig;
using transport_test::WaitFor;

namespace fs = std::filesystem;

// A pty name of this test process.
fs::path LinkPath(const std::string& name) {
  return fs::temp_directory_path() / ("hwlink_shared_" + std::to_string(getpid()) + "_" + name);
}

// Forwards to a HostSession, counting calls made off the context's threads and calls that
// overlapped another call of the same link.
class CheckedEndpoint final : public LinkEndpoint {
 public:
  CheckedEndpoint(HostSession& session, const ContextThreads& context)
      : session_(session), context_(context) {}

  void OnBytes(std::span<const uint8_t> bytes, TimePoint now) override {
    Call c(*this);
    session_.OnBytes(bytes, now);
  }
  void OnTimer(TimePoint now) override {
    Call c(*this);
    session_.OnTimer(now);
  }
  void TakeOutbox(TimePoint now, std::vector<uint8_t>& out) override {
    Call c(*this);
    session_.TakeOutbox(now, out);
  }
  TimePoint NextDeadline() const override {
    Call c(*this);
    return session_.NextDeadline();
  }
  void OnTransportUp(TimePoint now) override {
    Call c(*this);
    session_.OnTransportUp(now);
  }
  void OnTransportDown(TimePoint now) override {
    Call c(*this);
    session_.OnTransportDown(now);
  }
  std::string DumpDiagnostics(TimePoint now) const override {
    Call c(*this);
    return session_.DumpDiagnostics(now);
  }

  int off_context() const { return off_context_; }
  int overlaps() const { return overlaps_; }

 private:
  struct Call {
    explicit Call(const CheckedEndpoint& endpoint) : e(endpoint) {
      if (!e.context_.OnContext()) ++e.off_context_;
      if (e.inside_.fetch_add(1) != 0) ++e.overlaps_;
    }
    ~Call() { e.inside_.fetch_sub(1); }
    const CheckedEndpoint& e;
  };

  HostSession& session_;
  const ContextThreads& context_;
  mutable std::atomic<int> inside_{0}, off_context_{0}, overlaps_{0};
};

// A machine link as fdmd runs one: a HostSession on a SerialTransport on the shared context,
// its program submitted through Post, its progress published by the hook.
class Link {
 public:
  Link(ContextThreads& context, const fs::path& device, const std::vector<Command>& program)
      : context_(context),
        session_(std::make_unique<HostSession>(FastHostConfig())),
        checked_(std::make_unique<CheckedEndpoint>(*session_, context)) {
    SerialOptions o;
    o.device = device.string();
    o.baud = 250000;
    o.reconnect_min = 10ms;
    o.reconnect_max = 50ms;
    o.io = &context.io();
    auto t = SerialTransport::Start(o, *checked_, [this](TimePoint) { OnHook(); });
    EXPECT_TRUE(t) << t.error().ToString();
    if (!t) return;
    transport_ = std::move(*t);
    for (size_t i = 0; i < program.size(); i += 1000) {
      transport_->Post([this, &program, i] {
        for (size_t k = i; k < std::min(program.size(), i + 1000); ++k) {
          if (!session_->Submit(program[k])) ++submit_failures_;
        }
      });
    }
  }
  ~Link() {
    transport_.reset();  // before the endpoint it carries
  }

  bool ok() const { return transport_ != nullptr; }
  SerialTransport& transport() { return *transport_; }
  uint64_t exec_next() const { return exec_next_; }
  int hooks() const { return hooks_; }
  int off_context() const { return off_context_ + (checked_ ? checked_->off_context() : 0); }
  int overlaps() const { return checked_ ? checked_->overlaps() : 0; }
  int submit_failures() const { return submit_failures_; }

  // The transport first (Stop, its destructor), then the endpoint: no callback may touch it.
  void DestroyTransport() { transport_.reset(); }
  void DestroyEndpoint() {
    if (checked_) off_context_ += checked_->off_context();
    checked_.reset();
    session_.reset();
  }
  // From its own hook, once `executed` commands are known executed: the transport and the
  // endpoint are destroyed by the callback that is running.
  void DestroyFromHookAt(uint64_t executed) { destroy_at_ = executed; }
  bool destroyed_in_hook() const { return destroyed_in_hook_; }

 private:
  void OnHook() {
    ++hooks_;
    if (!context_.OnContext()) ++off_context_;
    exec_next_ = session_->exec_next();
    if (exec_next_ >= destroy_at_) {
      transport_.reset();
      DestroyEndpoint();
      destroyed_in_hook_ = true;
    }
  }

  ContextThreads& context_;
  std::unique_ptr<HostSession> session_;
  std::unique_ptr<CheckedEndpoint> checked_;
  std::unique_ptr<SerialTransport> transport_;
  std::atomic<uint64_t> exec_next_{0}, destroy_at_{UINT64_MAX};
  std::atomic<int> hooks_{0}, off_context_{0}, submit_failures_{0};
  std::atomic<bool> destroyed_in_hook_{false};
};

// Machines and links of `programs`, on a context of `threads` threads: every program executed
// exactly once, in order, the links streaming at the same time, every endpoint call on the
// context, no two of one link at once.
void StreamConcurrently(int threads, const std::vector<size_t>& programs) {
  ContextThreads context(threads);
  std::vector<std::vector<Command>> program;
  std::vector<std::unique_ptr<PtyMachine>> machines;
  for (size_t i = 0; i < programs.size(); ++i) {
    program.push_back(MakeProgram(programs[i], static_cast<uint32_t>(100 + i)));
  }
  for (size_t i = 0; i < programs.size(); ++i) {
    machines.push_back(std::make_unique<PtyMachine>(LinkPath(std::to_string(i)), program[i],
                                                    PtyMachineConfig("m" + std::to_string(i))));
    ASSERT_TRUE(machines.back()->ok());
    machines.back()->per_command = 50us;  // 10,000 commands take half a second at least
  }
  std::vector<std::unique_ptr<Link>> links;
  const int threads_before = transport_test::ThreadCount();
  for (size_t i = 0; i < programs.size(); ++i) {
    links.push_back(std::make_unique<Link>(context, machines[i]->link(), program[i]));
    ASSERT_TRUE(links.back()->ok());
  }
  EXPECT_EQ(transport_test::ThreadCount(), threads_before) << "a transport started a thread";
  for (auto& m : machines) m->Start();
  auto done = [&](size_t i) { return links[i]->exec_next() == program[i].size(); };
  // When the first link is done, every other one has been streaming too.
  ASSERT_TRUE(WaitFor(
      [&] {
        for (size_t i = 0; i < links.size(); ++i) {
          if (done(i) || machines[i]->stopped()) return true;
        }
        return false;
      },
      60s));
  for (size_t i = 0; i < links.size(); ++i) {
    EXPECT_GT(links[i]->exec_next(), 0u) << "link " << i << " had not started";
  }
  EXPECT_TRUE(WaitFor(
      [&] {
        for (size_t i = 0; i < links.size(); ++i) {
          if (!done(i) && !machines[i]->stopped()) return false;
        }
        return true;
      },
      60s));
  for (auto& m : machines) m->Join();
  for (size_t i = 0; i < links.size(); ++i) {
    SCOPED_TRACE("link " + std::to_string(i));
    EXPECT_EQ(machines[i]->error(), "");
    EXPECT_EQ(machines[i]->executed(), program[i].size());
    EXPECT_EQ(links[i]->exec_next(), program[i].size());
    EXPECT_EQ(links[i]->submit_failures(), 0);
    EXPECT_EQ(links[i]->off_context(), 0) << "a callback ran off the context's threads";
    EXPECT_EQ(links[i]->overlaps(), 0) << "two callbacks of one link overlapped";
    const TransportStatus s = links[i]->transport().status();
    EXPECT_TRUE(s.connected);
    EXPECT_EQ(s.opens, 1u);
    EXPECT_EQ(s.disconnects, 0u);
  }
}

TEST(SerialTransportShared, ThreeLinksOnOneThreadEachExecuteTheirProgramExactlyOnce) {
  StreamConcurrently(1, {10000, 10000, 10000});
}

TEST(SerialTransportShared, OnTwoThreadsTheCallbacksOfEachLinkNeverOverlap) {
  StreamConcurrently(2, {10000, 10000, 10000});
}

TEST(SerialTransportShared, ADeviceVanishesAndReturnsWhileTheOtherLinkKeepsStreaming) {
  ContextThreads context(1);
  const std::vector<Command> program_a = MakeProgram(6000, 1), program_b = MakeProgram(20000, 2);
  PtyMachine a(LinkPath("a"), program_a, PtyMachineConfig("a"));
  PtyMachine b(LinkPath("b"), program_b, PtyMachineConfig("b"));
  ASSERT_TRUE(a.ok() && b.ok());
  // A is unplugged for 300 ms at 1000 commands; B executes for 1 s at least, 50 us a command.
  a.unplug_when = [](const PtyMachine& m) { return m.unplugs() == 0 && m.executed() >= 1000; };
  a.unplugged_for = 300ms;
  b.per_command = 50us;
  Link link_a(context, a.link(), program_a), link_b(context, b.link(), program_b);
  ASSERT_TRUE(link_a.ok() && link_b.ok());
  a.Start();
  b.Start();
  ASSERT_TRUE(WaitFor([&] { return a.unplugged() || a.stopped(); }, 30s));
  const uint64_t b_at_unplug = link_b.exec_next();
  ASSERT_TRUE(WaitFor([&] { return link_a.transport().status().open_failures >= 1; }));
  ASSERT_TRUE(WaitFor([&] { return !a.unplugged(); }));
  const uint64_t b_at_replug = link_b.exec_next();
  EXPECT_LT(b_at_unplug, program_b.size()) << "B was done before A vanished: nothing shown";
  EXPECT_GT(b_at_replug, b_at_unplug) << "B stood still while A's device was gone";
  EXPECT_TRUE(WaitFor(
      [&] {
        return (link_a.exec_next() == program_a.size() || a.stopped()) &&
               (link_b.exec_next() == program_b.size() || b.stopped());
      },
      60s));
  a.Join();
  b.Join();
  EXPECT_EQ(a.error(), "");
  EXPECT_EQ(b.error(), "");
  EXPECT_EQ(a.executed(), program_a.size());
  EXPECT_EQ(b.executed(), program_b.size());
  EXPECT_EQ(a.unplugs(), 1);
  const TransportStatus sa = link_a.transport().status(), sb = link_b.transport().status();
  EXPECT_EQ(sa.disconnects, 1u);
  EXPECT_EQ(sa.opens, 2u);
  EXPECT_GE(sa.open_failures, 1u);  // the name was gone: retried with back-off
  EXPECT_TRUE(sa.connected);
  EXPECT_EQ(sb.disconnects, 0u);
  EXPECT_EQ(sb.opens, 1u);
  EXPECT_EQ(link_a.off_context() + link_b.off_context(), 0);
}

// Link A streams a long program beside B on a one-thread context; once A is well under way,
// `end` ends A (and returns once it has). Then nothing of A runs again (its hook would touch its
// destroyed endpoint; ASan and the hook count say so), a function posted to it is dropped, and B
// streams on to its end on the same context.
void EndOneLinkWhileTheOtherStreams(const std::function<void(ContextThreads&, Link&)>& end) {
  ContextThreads context(1);
  const std::vector<Command> program_a = MakeProgram(50000, 3), program_b = MakeProgram(20000, 4);
  PtyMachine a(LinkPath("a"), program_a, PtyMachineConfig("a"));
  PtyMachine b(LinkPath("b"), program_b, PtyMachineConfig("b"));
  ASSERT_TRUE(a.ok() && b.ok());
  a.per_command = 20us;  // A runs for 1 s at least, B for 0.4 s: both stream when A ends
  b.per_command = 20us;
  auto link_a = std::make_unique<Link>(context, a.link(), program_a);
  Link link_b(context, b.link(), program_b);
  ASSERT_TRUE(link_a->ok() && link_b.ok());
  a.Start();
  b.Start();
  ASSERT_TRUE(WaitFor([&] { return link_a->exec_next() >= 1000 || a.stopped(); }, 30s));
  ASSERT_FALSE(a.stopped()) << a.error();
  end(context, *link_a);
  const int hooks_at_end = link_a->hooks();
  const uint64_t b_at_end = link_b.exec_next();
  EXPECT_TRUE(WaitFor([&] { return link_b.exec_next() == program_b.size() || b.stopped(); }, 60s));
  EXPECT_LT(b_at_end, program_b.size()) << "B was done before A ended: nothing shown";
  b.Join();
  EXPECT_EQ(b.error(), "");
  EXPECT_EQ(b.executed(), program_b.size());
  EXPECT_EQ(link_a->hooks(), hooks_at_end) << "A ran a callback after it ended";
  EXPECT_LT(link_a->exec_next(), program_a.size());
  EXPECT_EQ(link_a->off_context() + link_b.off_context(), 0);
  a.Join();
  link_a.reset();  // whatever is left of A, while the context still runs
  EXPECT_TRUE(link_b.transport().status().connected);
}

TEST(SerialTransportShared, StopFromAnotherThreadEndsItsCallbacksBeforeItReturns) {
  EndOneLinkWhileTheOtherStreams([](ContextThreads&, Link& a) {
    a.transport().Stop();
    a.DestroyEndpoint();  // allowed once Stop has returned
    std::atomic<bool> ran{false};
    a.transport().Post([&ran] { ran = true; });
    std::this_thread::sleep_for(50ms);
    EXPECT_FALSE(ran.load()) << "a function posted after Stop ran";
    const TransportStatus s = a.transport().status();
    EXPECT_FALSE(s.connected);
    EXPECT_EQ(s.last_error, "stopped");
  });
}

TEST(SerialTransportShared, StopFromAHandlerOnTheContextReturnsWithoutWaitingForIt) {
  EndOneLinkWhileTheOtherStreams([](ContextThreads& context, Link& a) {
    std::atomic<bool> stopped{false};
    // The context's only thread runs this handler: Stop must not wait for the context.
    boost::asio::post(context.io(), [&] {
      a.transport().Stop();
      a.DestroyEndpoint();
      stopped = true;
    });
    ASSERT_TRUE(WaitFor([&] { return stopped.load(); }, 10s)) << "Stop on the context hung";
    EXPECT_FALSE(a.transport().status().connected);
  });
}

TEST(SerialTransportShared, DestroyedFromItsOwnCallbackWhileTheOthersRun) {
  EndOneLinkWhileTheOtherStreams([](ContextThreads&, Link& a) {
    a.DestroyFromHookAt(a.exec_next() + 500);
    ASSERT_TRUE(WaitFor([&] { return a.destroyed_in_hook(); }, 30s));
  });
}

TEST(SerialTransportShared, DestroyingOneTransportLeavesTheOthersStreaming) {
  EndOneLinkWhileTheOtherStreams([](ContextThreads&, Link& a) {
    a.DestroyTransport();  // the destructor, from the test's thread, while the context runs
    a.DestroyEndpoint();
  });
}

TEST(SerialTransportShared, StopNeedsNoRunningContext) {
  PtyMachine m(LinkPath("idle"), {}, PtyMachineConfig("idle"));
  ASSERT_TRUE(m.ok());
  boost::asio::io_context io;  // nobody runs it yet
  HostSession host(FastHostConfig());
  SerialOptions o;
  o.device = m.link().string();
  o.io = &io;
  std::atomic<int> hooks{0};
  std::atomic<bool> ran{false};
  {
    auto t = SerialTransport::Start(o, host, [&](TimePoint) { ++hooks; });
    ASSERT_TRUE(t) << t.error().ToString();
    EXPECT_TRUE((*t)->status().connected);  // opened inside Start
    (*t)->Post([&] { ran = true; });
    (*t)->Stop();
    EXPECT_FALSE((*t)->status().connected);
  }
  // The handlers queued before Stop run now, and return at once.
  io.run();
  EXPECT_FALSE(ran.load());
  EXPECT_EQ(hooks.load(), 0);
  EXPECT_EQ(host.state(), HostState::kHandshaking);
}

}  // namespace
}  // namespace fdm::hwlink
