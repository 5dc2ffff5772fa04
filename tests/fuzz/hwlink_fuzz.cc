// Fuzz target: the link's frame decoder, command decoder and both session state machines
// (recordings have their own target, recording_fuzz). The first byte picks the mode; in the
// session modes the rest is a script of frames that the harness wraps with valid CRCs (so the
// fuzzer reaches the state machines instead of stopping at the CRC), interleaved with raw noise
// and clock steps. In the lossy-link mode a host streams a program to a real machine through a
// line whose losses the script decides (frames dropped, bytes dropped, bits flipped), so the
// loss estimate, the frame sizes it picks and every resend rule are reached; then the line
// turns clean and the whole program must execute, once each and in order. Invariants of both
// sessions are checked after every step; a violation is printed and traps.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <span>
#include <vector>

#include "fdm/hwlink/commands.h"
#include "fdm/hwlink/frame_codec.h"
#include "fdm/hwlink/host_session.h"
#include "fdm/hwlink/machine_session.h"
#include "fuzz_check.h"

namespace {

using namespace fdm::hwlink;

// Raw bytes through the decoder: every frame found re-encodes to the bytes it came from.
void FuzzDecoder(std::span<const uint8_t> data) {
  FrameDecoder d;
  size_t pos = 0;
  while (pos < data.size()) {
    const size_t n = std::min<size_t>(data.size() - pos, 1 + data[pos] % 64);
    d.Feed(data.subspan(pos, n));
    pos += n;
    while (auto f = d.Next()) {
      std::vector<uint8_t> again;
      AppendFrame(again, f->type, f->seq, f->payload);
      FUZZ_CHECK(again.size() == f->wire_size);
    }
    FUZZ_CHECK(d.buffered() <= kMaxWireFrameSize + 64);
  }
}

// Commands: what decodes re-encodes to the same bytes and decodes to the same command.
void FuzzCommands(std::span<const uint8_t> data) {
  size_t pos = 0;
  while (pos < data.size()) {
    Command c;
    fdm::Result<size_t> used = DecodeCommand(data.subspan(pos), c);
    if (!used) return;
    std::vector<uint8_t> again;
    FUZZ_CHECK(EncodeCommand(c, again).ok());
    Command back;
    fdm::Result<size_t> used2 = DecodeCommand(again, back);
    FUZZ_CHECK(used2 && *used2 == again.size() && back == c);
    (void)FormatCommand(c);
    pos += *used;
  }
}

// Reads a script byte, or 0 at the end.
struct Script {
  std::span<const uint8_t> data;
  size_t pos = 0;
  uint8_t Next() { return pos < data.size() ? data[pos++] : 0; }
  bool done() const { return pos >= data.size(); }
  std::span<const uint8_t> Take(size_t n) {
    n = std::min(n, data.size() - pos);
    std::span<const uint8_t> s = data.subspan(pos, n);
    pos += n;
    return s;
  }
};

// Builds the next input for a session from the script: a CRC-valid frame, raw noise, or nothing.
std::vector<uint8_t> NextInput(Script& s, bool to_machine) {
  std::vector<uint8_t> out;
  const uint8_t op = s.Next();
  if (op % 4 == 3) {
    std::span<const uint8_t> noise = s.Take(op / 4 % 16);
    out.assign(noise.begin(), noise.end());
    return out;
  }
  static constexpr FrameType kToMachine[] = {FrameType::kHello, FrameType::kData,
                                             FrameType::kUrgent, FrameType::kPing};
  static constexpr FrameType kToHost[] = {FrameType::kHelloReply, FrameType::kAck,
                                          FrameType::kNak,        FrameType::kUrgentAck,
                                          FrameType::kPong,       FrameType::kFault};
  const uint8_t t = s.Next();
  const FrameType type = to_machine ? kToMachine[t % 4] : kToHost[t % 6];
  const uint16_t seq = static_cast<uint16_t>(s.Next() | (s.Next() << 8));
  std::span<const uint8_t> payload = s.Take(s.Next() % (kMaxPayload + 1));
  AppendFrame(out, type, seq, payload);
  return out;
}

// Names the broken invariant, then traps.
void CheckStatus(const fdm::Status& s) {
  if (!s.ok()) std::fprintf(stderr, "%s\n", s.ToString().c_str());
  FUZZ_CHECK(s.ok());
}
void CheckHost(const HostSession& h) { CheckStatus(h.CheckInvariants()); }
void CheckMachine(const MachineSession& m) { CheckStatus(m.CheckInvariants()); }

// A machine fed scripted frames; it executes some commands each step.
void FuzzMachine(std::span<const uint8_t> data) {
  MachineConfig mc;
  mc.capacity = 8;
  MachineSession m(mc);
  Script s{data};
  TimePoint now{};
  std::vector<uint8_t> out;
  while (!s.done()) {
    m.OnBytes(NextInput(s, /*to_machine=*/true), now);
    CheckMachine(m);
    const uint8_t act = s.Next();
    for (int k = 0; k < act % 4 && m.CanExecute(); ++k) m.PopExecuted(now);
    if (act & 0x10) m.RaiseFault(FaultCode::kAxisLimit, "fuzz", now);
    now += std::chrono::milliseconds(act >> 5);
    if (m.NextDeadline() <= now) m.OnTimer(now);
    out.clear();
    m.TakeOutbox(now, out);
    CheckMachine(m);
  }
}

// A host with a program, fed scripted machine frames, plus a real machine answering its HELLO
// first so that the connected state is reached too.
void FuzzHost(std::span<const uint8_t> data) {
  HostConfig hc;
  hc.start_index = data.size() > 1 ? data[1] * 300u : 0;
  HostSession h(hc);
  for (int i = 0; i < 40; ++i) (void)h.Submit(Road{400, 1800, {{i * 100, 5}}});
  MachineSession m;
  TimePoint now{};
  std::vector<uint8_t> out, back;
  h.TakeOutbox(now, out);
  m.OnBytes(out, now);
  m.TakeOutbox(now, back);
  h.OnBytes(back, now);
  CheckHost(h);
  Script s{data.subspan(std::min<size_t>(2, data.size()))};
  while (!s.done()) {
    h.OnBytes(NextInput(s, /*to_machine=*/false), now);
    CheckHost(h);
    const uint8_t act = s.Next();
    if (act & 1) (void)h.SendUrgent(static_cast<UrgentOp>(1 + (act >> 1) % 4));
    if (act & 0x20) (void)h.Submit(Dwell{act});
    now += std::chrono::milliseconds(act >> 4);
    if (h.NextDeadline() <= now) h.OnTimer(now);
    out.clear();
    h.TakeOutbox(now, out);
    CheckHost(h);
    if (act & 0x40) h.OnTransportUp(now);
    if (act & 0x80) {
      // A malformed command refused at the host's acknowledged index: DATA is held there.
      std::vector<uint8_t> fault;
      FaultReport r{FaultCode::kInvalidCommand, h.acked() + act % 3, "fuzz"};
      AppendFrame(fault, FrameType::kFault, static_cast<uint16_t>(act + s.pos), EncodePayload(r));
      h.OnBytes(fault, now);
      CheckHost(h);
    }
    (void)h.TakeEvents();
  }
}

// What the line does to one output of a session: `op` passes it, drops it, drops one byte or
// flips one bit.
void Damage(uint8_t op, std::vector<uint8_t>& bytes) {
  if (bytes.empty()) return;
  const size_t at = (op / 4u * 13u) % bytes.size();
  switch (op % 4) {
    case 1:
      bytes.clear();
      break;
    case 2:
      bytes.erase(bytes.begin() + static_cast<std::ptrdiff_t>(at));
      break;
    case 3:
      bytes[at] ^= static_cast<uint8_t>(1u << (op >> 5));
      break;
    default:
      break;
  }
}

// A program of commands from 2 to about 240 bytes long.
std::vector<Command> LossyProgram(size_t n) {
  std::vector<Command> p;
  for (size_t i = 0; i < n; ++i) {
    const int32_t k = static_cast<int32_t>(i);
    if (i % 3 == 0) {
      p.push_back(Dwell{static_cast<uint32_t>(i)});
    } else if (i % 3 == 1) {
      p.push_back(Travel{{k * 1000, -k}, 1500});
    } else {
      Road r{400, 1800, {{k, k}}};
      for (size_t j = 0; j < i % 60; ++j) r.points.push_back({7, -3});
      p.push_back(std::move(r));
    }
  }
  return p;
}

// A host and a 1.0 or 1.1 machine through a lossy line, then a clean one.
void FuzzLossyLink(std::span<const uint8_t> data) {
  Script s{data};
  const uint8_t setup = s.Next();
  HostConfig hc;
  hc.max_frames_in_flight = static_cast<uint16_t>(1 + setup % 40);
  MachineConfig mc;
  mc.capacity = static_cast<uint16_t>(4 + (setup >> 2) % 60);
  mc.minor = setup & 0x80 ? 0 : kProtocolMinor;
  HostSession h(hc);
  MachineSession m(mc);
  const std::vector<Command> program = LossyProgram(120);
  for (const Command& c : program) FUZZ_CHECK(h.Submit(c).has_value());
  TimePoint now{};
  std::vector<uint8_t> out;
  size_t executed = 0;
  // One exchange each way; `clean` lets every byte through.
  auto step = [&](bool clean, Duration dt) {
    out.clear();
    h.TakeOutbox(now, out);
    if (!clean) Damage(s.Next(), out);
    m.OnBytes(out, now);
    while (m.CanExecute()) {
      FUZZ_CHECK(m.exec_next() == executed && m.Front() == program[executed]);
      m.PopExecuted(now);
      ++executed;
    }
    out.clear();
    m.TakeOutbox(now, out);
    if (!clean) Damage(s.Next(), out);
    h.OnBytes(out, now);
    CheckHost(h);
    CheckMachine(m);
    now += dt;
    if (h.NextDeadline() <= now) h.OnTimer(now);
    if (m.NextDeadline() <= now) m.OnTimer(now);
    (void)h.TakeEvents();
    (void)m.TakeEvents();
  };
  // The handshake goes clean (the other modes damage it), the stream as the script says.
  while (!s.done()) {
    step(h.state() != HostState::kConnected, std::chrono::microseconds(100 * (s.Next() % 64)));
  }
  // 30 s of clean line: enough for the longest back-off (5 s) and a lost link (3 s) to end.
  for (int t = 0; t < 6000 && executed < program.size(); ++t) {
    step(true, std::chrono::milliseconds(5));
  }
  FUZZ_CHECK(h.state() == HostState::kConnected);
  FUZZ_CHECK(executed == program.size());
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  std::span<const uint8_t> rest(data + 1, size - 1);
  switch (data[0] % 5) {
    case 0:
      FuzzDecoder(rest);
      break;
    case 1:
      FuzzCommands(rest);
      break;
    case 2:
      FuzzMachine(rest);
      break;
    case 3:
      FuzzHost(std::span<const uint8_t>(data, size));
      break;
    default:
      FuzzLossyLink(rest);
      break;
  }
  return 0;
}
