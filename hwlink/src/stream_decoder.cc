#include "fdm/hwlink/stream_decoder.h"

#include <chrono>
#include <cinttypes>
#include <cstdio>

#include "fdm/hwlink/commands.h"
#include "fdm/hwlink/endpoint.h"
#include "fdm/hwlink/messages.h"

namespace fdm::hwlink {
namespace {

// printf into a std::string.
template <typename... Args>
std::string Fmt(const char* format, Args... args) {
  char buf[256];
  std::snprintf(buf, sizeof buf, format, args...);
  return buf;
}

unsigned long long U(uint64_t v) { return static_cast<unsigned long long>(v); }

std::string Version(uint8_t major, uint8_t minor) {
  return std::to_string(major) + "." + std::to_string(minor);
}

std::string Decidegrees(int v) {
  return Fmt("%s%d.%dC", v < 0 ? "-" : "", (v < 0 ? -v : v) / 10, (v < 0 ? -v : v) % 10);
}

// Widens indices the way the sessions do: relative to the last index seen in either direction.
class IndexTracker {
 public:
  uint64_t Widen(uint16_t wire) const { return WidenIndex(ref_, wire); }
  void Set(uint64_t index) { ref_ = index; }

 private:
  uint64_t ref_ = 0;
};

std::string DescribeHello(std::span<const uint8_t> p, IndexTracker& idx) {
  Hello m;
  if (!DecodePayload(p, m)) {
    uint8_t major = 0, minor = 0;
    if (PeekVersion(p, major, minor))
      return "HELLO v" + Version(major, minor) + " (unknown layout)";
    return "HELLO malformed";
  }
  idx.Set(m.base);
  return Fmt("HELLO v%s nonce=0x%08x base=#%llu", Version(m.major, m.minor).c_str(), m.nonce,
             U(m.base));
}

std::string DescribeHelloReply(std::span<const uint8_t> p, IndexTracker& idx) {
  HelloReply m;
  if (!DecodePayload(p, m)) {
    uint8_t major = 0, minor = 0;
    if (PeekVersion(p, major, minor)) {
      return "HELLO_REPLY v" + Version(major, minor) + " (unknown layout)";
    }
    return "HELLO_REPLY malformed";
  }
  idx.Set(m.recv_next);
  return Fmt(
      "HELLO_REPLY v%s %s nonce=0x%08x id=\"%s\" capacity=%u max_payload=%u "
      "resolution=%unm executed<#%llu received<#%llu state=%s",
      Version(m.major, m.minor).c_str(), m.accepted ? "accepted" : "REFUSED", m.nonce,
      m.machine_id.c_str(), m.capacity, m.max_payload, m.resolution_nm, U(m.exec_next),
      U(m.recv_next), std::string(MachineStateName(m.state)).c_str());
}

void DescribeData(DecodedFrame& f, std::span<const uint8_t> p, IndexTracker& idx, uint64_t& total) {
  f.first_index = idx.Widen(f.seq);
  Result<std::vector<Command>> cmds = DecodeCommands(p);
  if (!cmds) {
    f.summary =
        Fmt("DATA first=#%llu malformed: %s", U(f.first_index), cmds.error().message().c_str());
    return;
  }
  f.summary =
      Fmt("DATA first=#%llu (%zu commands, %zu bytes)", U(f.first_index), cmds->size(), p.size());
  for (size_t k = 0; k < cmds->size(); ++k) {
    f.commands.push_back(Fmt("#%llu ", U(f.first_index + k)) + FormatCommand((*cmds)[k]));
  }
  total += cmds->size();
  idx.Set(f.first_index + cmds->size());
}

std::string DescribeCredit(const char* name, const CreditReport& m, IndexTracker& idx,
                           const std::string& extra) {
  const uint64_t recv = idx.Widen(m.recv_lo);
  const uint64_t exec = recv - static_cast<uint16_t>(m.recv_lo - m.exec_lo);
  return Fmt("%s%s received<#%llu executed<#%llu free=%u state=%s", name, extra.c_str(), U(recv),
             U(exec), m.free, std::string(MachineStateName(m.state)).c_str());
}

std::string DescribeUrgentAck(std::span<const uint8_t> p, uint16_t seq) {
  UrgentAck m;
  if (!DecodePayload(p, m)) return "URGENT_ACK malformed";
  return Fmt("URGENT_ACK seq=%u %s state=%s fault=%s executed<#%llu received<#%llu free=%u ", seq,
             std::string(UrgentOpName(m.op)).c_str(),
             std::string(MachineStateName(m.state)).c_str(),
             std::string(FaultCodeName(m.fault)).c_str(), U(m.exec_next), U(m.recv_next), m.free) +
         "liquefier=" + Decidegrees(m.liquefier_decidegrees) +
         " chamber=" + Decidegrees(m.chamber_decidegrees);
}

// Fills the summary (and commands) of one frame.
void Describe(DecodedFrame& f, std::span<const uint8_t> p, IndexTracker& idx, uint64_t& total) {
  CreditReport credit;
  UrgentRequest urgent;
  FaultReport fault;
  switch (static_cast<FrameType>(f.type)) {
    case FrameType::kHello:
      f.summary = DescribeHello(p, idx);
      return;
    case FrameType::kHelloReply:
      f.summary = DescribeHelloReply(p, idx);
      return;
    case FrameType::kData:
      DescribeData(f, p, idx, total);
      return;
    case FrameType::kPing:
      f.summary = Fmt("PING token=%u", f.seq);
      return;
    case FrameType::kAck:
    case FrameType::kNak:
      f.summary = DecodeAckPayload(p, f.seq, credit)
                      ? DescribeCredit(f.type == 0x82 ? "ACK" : "NAK", credit, idx, "")
                      : "ACK malformed";
      return;
    case FrameType::kPong:
      f.summary = DecodePongPayload(p, credit)
                      ? DescribeCredit("PONG", credit, idx, Fmt(" token=%u", f.seq))
                      : "PONG malformed";
      return;
    case FrameType::kUrgent:
      f.summary = DecodePayload(p, urgent)
                      ? Fmt("URGENT seq=%u %s", f.seq, std::string(UrgentOpName(urgent.op)).c_str())
                      : "URGENT malformed";
      return;
    case FrameType::kUrgentAck:
      f.summary = DescribeUrgentAck(p, f.seq);
      return;
    case FrameType::kFault:
      f.summary = DecodePayload(p, fault)
                      ? Fmt("FAULT number=%u %s at command #%llu: ", f.seq,
                            std::string(FaultCodeName(fault.code)).c_str(), U(fault.index)) +
                            fault.message
                      : "FAULT malformed";
      return;
  }
  f.summary = Fmt("UNKNOWN type=0x%02x seq=%u len=%zu", f.type, f.seq, p.size());
}

}  // namespace

DecodedStream DecodeChunks(const std::vector<RecordedChunk>& chunks) {
  DecodedStream out;
  FrameDecoder decoders[2];
  IndexTracker idx;
  for (const RecordedChunk& c : chunks) {
    FrameDecoder& d = decoders[static_cast<int>(c.direction)];
    d.Feed(c.bytes);
    while (auto view = d.Next()) {
      DecodedFrame f;
      f.direction = c.direction;
      f.offset = c.offset;
      f.type = static_cast<uint8_t>(view->type);
      f.seq = view->seq;
      f.wire_size = view->wire_size;
      Describe(f, view->payload, idx, out.commands);
      out.frames.push_back(std::move(f));
    }
  }
  out.host_to_machine = decoders[0].counters();
  out.machine_to_host = decoders[1].counters();
  return out;
}

namespace {

double Seconds(Duration d) {
  return static_cast<double>(std::chrono::duration_cast<std::chrono::microseconds>(d).count()) /
         1e6;
}

std::string CounterLine(const char* name, const DecoderCounters& c) {
  return Fmt("%s: %llu frames, %llu CRC errors, %llu resyncs, %llu bytes skipped\n", name,
             U(c.frames), U(c.crc_errors), U(c.resyncs), U(c.bytes_skipped));
}

void CountersJson(JsonWriter& out, const char* key, const DecoderCounters& c) {
  out.Key(key).BeginObject();
  out.Member("frames", c.frames).Member("crc_errors", c.crc_errors);
  out.Member("resyncs", c.resyncs).Member("bytes_skipped", c.bytes_skipped);
  out.EndObject();
}

}  // namespace

std::string FormatDecoded(const DecodedStream& stream) {
  std::string out;
  for (const DecodedFrame& f : stream.frames) {
    out += Fmt("%12.6f %s ", Seconds(f.offset),
               f.direction == Direction::kHostToMachine ? "H>M" : "M>H");
    out += f.summary + "\n";
    for (const std::string& c : f.commands) out += "             " + c + "\n";
  }
  out += CounterLine("host to machine", stream.host_to_machine);
  out += CounterLine("machine to host", stream.machine_to_host);
  return out;
}

void WriteDecodedJson(const DecodedStream& stream, JsonWriter& out) {
  out.BeginObject().Key("frames").BeginArray();
  for (const DecodedFrame& f : stream.frames) {
    out.BeginObject();
    out.Member("time_s", Seconds(f.offset));
    out.Member("direction",
               f.direction == Direction::kHostToMachine ? "host_to_machine" : "machine_to_host");
    out.Member("type", FrameTypeName(static_cast<FrameType>(f.type)));
    out.Member("seq", static_cast<uint32_t>(f.seq));
    out.Member("wire_bytes", static_cast<uint64_t>(f.wire_size));
    out.Member("summary", f.summary);
    if (f.type == static_cast<uint8_t>(FrameType::kData)) {
      out.Member("first_index", f.first_index).Key("commands").BeginArray();
      for (const std::string& c : f.commands) out.String(c);
      out.EndArray();
    }
    out.EndObject();
  }
  out.EndArray();
  out.Member("commands", stream.commands);
  CountersJson(out, "host_to_machine", stream.host_to_machine);
  CountersJson(out, "machine_to_host", stream.machine_to_host);
  out.EndObject();
}

}  // namespace fdm::hwlink
