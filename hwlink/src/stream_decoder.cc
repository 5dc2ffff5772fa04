#include "fdm/hwlink/stream_decoder.h"

#include <fmt/format.h>

#include <chrono>

#include "fdm/common/json_writer.h"
#include "fdm/hwlink/commands.h"
#include "fdm/hwlink/endpoint.h"
#include "fdm/hwlink/messages.h"

namespace fdm::hwlink {
namespace {

std::string Version(uint8_t major, uint8_t minor) { return fmt::format("{}.{}", major, minor); }

std::string Decidegrees(int v) {
  return fmt::format("{}{}.{}C", v < 0 ? "-" : "", (v < 0 ? -v : v) / 10, (v < 0 ? -v : v) % 10);
}

// "HELLO v1.0 (unknown layout)" or "HELLO malformed", for a payload that does not decode.
std::string Undecodable(std::string_view name, std::span<const uint8_t> p) {
  uint8_t major = 0, minor = 0;
  if (PeekVersion(p, major, minor)) {
    return fmt::format("{} v{} (unknown layout)", name, Version(major, minor));
  }
  return fmt::format("{} malformed", name);
}

std::string DescribeHello(std::span<const uint8_t> p, uint64_t& index_ref) {
  Hello m;
  if (!DecodePayload(p, m)) return Undecodable("HELLO", p);
  index_ref = m.base;
  return fmt::format("HELLO v{} nonce=0x{:08x} base=#{}", Version(m.major, m.minor), m.nonce,
                     m.base);
}

std::string DescribeHelloReply(std::span<const uint8_t> p, uint64_t& index_ref) {
  HelloReply m;
  if (!DecodePayload(p, m)) return Undecodable("HELLO_REPLY", p);
  index_ref = m.recv_next;
  std::string out = fmt::format(
      "HELLO_REPLY v{} {} nonce=0x{:08x} id=\"{}\" capacity={} max_payload={} resolution={}nm "
      "executed<#{} received<#{} state={}",
      Version(m.major, m.minor), m.accepted ? "accepted" : "REFUSED", m.nonce, m.machine_id,
      m.capacity, m.max_payload, m.resolution_nm, m.exec_next, m.recv_next,
      MachineStateName(m.state));
  if (m.reports_end) out += fmt::format(" reports-next={}", *m.reports_end);
  return out;
}

void DescribeData(DecodedFrame& f, std::span<const uint8_t> p, uint64_t& index_ref,
                  uint64_t& total) {
  f.first_index = WidenIndex(index_ref, f.seq);
  Result<std::vector<Command>> cmds = DecodeCommands(p);
  if (!cmds) {
    f.summary = fmt::format("DATA first=#{} malformed: {}", f.first_index, cmds.error().message());
    return;
  }
  f.summary =
      fmt::format("DATA first=#{} ({} commands, {} bytes)", f.first_index, cmds->size(), p.size());
  for (size_t k = 0; k < cmds->size(); ++k) {
    f.commands.push_back(fmt::format("#{} {}", f.first_index + k, FormatCommand((*cmds)[k])));
  }
  total += cmds->size();
  index_ref = f.first_index + cmds->size();
}

// The summary of an ACK, NAK or PONG, and the runs it reports held (widened like recv_lo;
// shown inclusive, "held=#9..#11,#20..#24").
void DescribeCredit(DecodedFrame& f, std::string_view name, const CreditReport& m,
                    uint64_t index_ref, std::string_view extra) {
  const uint64_t recv = WidenIndex(index_ref, m.recv_lo);
  const uint64_t exec = recv - static_cast<uint16_t>(m.recv_lo - m.exec_lo);
  f.summary = fmt::format("{}{} received<#{} executed<#{} free={} state={}", name, extra, recv,
                          exec, m.free, MachineStateName(m.state));
  for (const SackRange& r : m.sack) {
    const uint64_t begin = WidenIndex(recv, r.begin_lo), end = WidenIndex(recv, r.end_lo);
    f.held.emplace_back(begin, end);
    fmt::format_to(std::back_inserter(f.summary), "{}#{}..#{}", f.held.size() == 1 ? " held=" : ",",
                   begin, end - 1);
  }
}

std::string DescribeUrgentAck(std::span<const uint8_t> p, uint16_t seq) {
  UrgentAck m;
  if (!DecodePayload(p, m)) return "URGENT_ACK malformed";
  return fmt::format(
      "URGENT_ACK seq={} {} state={} fault={} executed<#{} received<#{} free={} liquefier={} "
      "chamber={}",
      seq, UrgentOpName(m.op), MachineStateName(m.state), FaultCodeName(m.fault), m.exec_next,
      m.recv_next, m.free, Decidegrees(m.liquefier_decidegrees),
      Decidegrees(m.chamber_decidegrees));
}

std::string DescribeReport(std::span<const uint8_t> p) {
  MachineReport m;
  if (!DecodePayload(p, m)) return "REPORT malformed";
  if (m.kind != static_cast<uint8_t>(ReportKind::kRoadMeasured)) {
    return fmt::format("REPORT number={} kind={} (unknown)", m.number, m.kind);
  }
  const MeasuredRoad& r = m.road;
  return fmt::format(
      "REPORT number={} road #{} measured width={:.3f}mm (commanded {:.3f}mm) thickness={:.3f}mm "
      "z={:.3f}mm flow={:.3f}mm3/s",
      m.number, r.index, r.measured_width_um * 1e-3, r.commanded_width_um * 1e-3,
      r.thickness_um * 1e-3, r.z_um * 1e-3, r.flow_nl_s * 1e-3);
}

// Fills the summary (and commands) of one frame.
void Describe(DecodedFrame& f, std::span<const uint8_t> p, uint64_t& index_ref, uint64_t& total) {
  CreditReport credit;
  UrgentRequest urgent;
  FaultReport fault;
  const auto type = static_cast<FrameType>(f.type);
  switch (type) {
    case FrameType::kHello:
      f.summary = DescribeHello(p, index_ref);
      return;
    case FrameType::kHelloReply:
      f.summary = DescribeHelloReply(p, index_ref);
      return;
    case FrameType::kData:
      DescribeData(f, p, index_ref, total);
      return;
    case FrameType::kPing: {
      PingRequest ping;
      DecodePayload(p, ping);
      f.summary = ping.report_next
                      ? fmt::format("PING token={} reports-from={}", f.seq, *ping.report_next)
                      : fmt::format("PING token={}", f.seq);
      return;
    }
    case FrameType::kAck:
    case FrameType::kNak:
      if (DecodeAckPayload(p, f.seq, credit)) {
        DescribeCredit(f, FrameTypeName(type), credit, index_ref, "");
      } else {
        f.summary = fmt::format("{} malformed", FrameTypeName(type));
      }
      return;
    case FrameType::kPong:
      if (std::optional<PongStatus> status; DecodePongPayload(p, credit, &status)) {
        DescribeCredit(f, "PONG", credit, index_ref, fmt::format(" token={}", f.seq));
        if (status) {
          fmt::format_to(std::back_inserter(f.summary), " plate={} reports={}..{}",
                         PlateStateName(status->plate), status->reports_begin, status->reports_end);
        }
      } else {
        f.summary = "PONG malformed";
      }
      return;
    case FrameType::kUrgent:
      f.summary = DecodePayload(p, urgent)
                      ? fmt::format("URGENT seq={} {}", f.seq, UrgentOpName(urgent.op))
                      : "URGENT malformed";
      return;
    case FrameType::kUrgentAck:
      f.summary = DescribeUrgentAck(p, f.seq);
      return;
    case FrameType::kFault:
      f.summary = DecodePayload(p, fault)
                      ? fmt::format("FAULT number={} {} at command #{}: {}", f.seq,
                                    FaultCodeName(fault.code), fault.index, fault.message)
                      : "FAULT malformed";
      return;
    case FrameType::kReport:
      f.summary = DescribeReport(p);
      return;
  }
  f.summary = fmt::format("UNKNOWN type=0x{:02x} seq={} len={}", f.type, f.seq, p.size());
}

double Seconds(Duration d) {
  return static_cast<double>(std::chrono::duration_cast<std::chrono::microseconds>(d).count()) /
         1e6;
}

std::string_view DirectionName(Direction d) {
  return d == Direction::kHostToMachine ? "host to machine" : "machine to host";
}

void CounterLine(const StreamDecoder& decoder, Direction d, std::string& out) {
  const DecoderCounters& c = decoder.counters(d);
  fmt::format_to(std::back_inserter(out),
                 "{}: {} frames, {} CRC errors, {} resyncs, {} bytes skipped", DirectionName(d),
                 c.frames, c.crc_errors, c.resyncs, c.bytes_skipped);
  if (const size_t n = decoder.unfinished_bytes(d)) {
    fmt::format_to(std::back_inserter(out), ", {} bytes of an unfinished frame at the end", n);
  }
  out += '\n';
}

void CountersJson(JsonWriter& out, const StreamDecoder& decoder, Direction d) {
  const DecoderCounters& c = decoder.counters(d);
  out.Key(d == Direction::kHostToMachine ? "host_to_machine" : "machine_to_host").BeginObject();
  out.Member("frames", c.frames).Member("crc_errors", c.crc_errors);
  out.Member("resyncs", c.resyncs).Member("bytes_skipped", c.bytes_skipped);
  out.Member("unfinished_bytes", static_cast<uint64_t>(decoder.unfinished_bytes(d)));
  out.EndObject();
}

// Appends `json` (a pretty-printed value) as if it stood `depth` levels deep.
// ACK, NAK and PONG: the frames that report credits and held runs.
bool IsCreditReport(uint8_t type) {
  const auto t = static_cast<FrameType>(type);
  return t == FrameType::kAck || t == FrameType::kNak || t == FrameType::kPong;
}

void AppendIndented(std::string& out, const std::string& json, size_t depth) {
  for (char c : json) {
    out += c;
    if (c == '\n') out.append(2 * depth, ' ');  // strings in JSON hold no raw newline
  }
}

}  // namespace

void StreamDecoder::Feed(Direction direction, Duration offset, std::span<const uint8_t> bytes,
                         const FrameSink& sink) {
  Side& side = at(direction);
  side.decoder.Feed(bytes);
  side.fed += bytes.size();
  while (std::optional<FrameView> view = side.decoder.Next()) {
    DecodedFrame& f = frame_;
    f.direction = direction;
    f.offset = offset;
    f.type = static_cast<uint8_t>(view->type);
    f.seq = view->seq;
    f.wire_size = view->wire_size;
    f.first_index = 0;
    f.commands.clear();
    f.held.clear();
    Describe(f, view->payload, index_ref_, commands_);
    side.frame_end = side.fed - side.decoder.buffered();
    ++frames_;
    last_frame_time_ = offset;
    sink(f);
  }
}

void AppendFrameText(const DecodedFrame& f, std::string& out) {
  fmt::format_to(std::back_inserter(out), "{:12.6f} {} {}\n", Seconds(f.offset),
                 f.direction == Direction::kHostToMachine ? "H>M" : "M>H", f.summary);
  for (const std::string& c : f.commands)
    fmt::format_to(std::back_inserter(out), "{:13}{}\n", "", c);
}

void AppendCountersText(const StreamDecoder& decoder, std::string& out) {
  CounterLine(decoder, Direction::kHostToMachine, out);
  CounterLine(decoder, Direction::kMachineToHost, out);
}

DecodedJsonStream::DecodedJsonStream(std::string& out) : out_(out) { out_ += "{\n  \"frames\": ["; }

void DecodedJsonStream::Frame(const DecodedFrame& f) {
  JsonWriter w;
  w.BeginObject();
  w.Member("time_s", Seconds(f.offset));
  w.Member("direction",
           f.direction == Direction::kHostToMachine ? "host_to_machine" : "machine_to_host");
  w.Member("type", FrameTypeName(static_cast<FrameType>(f.type)));
  w.Member("seq", static_cast<uint32_t>(f.seq));
  w.Member("wire_bytes", static_cast<uint64_t>(f.wire_size));
  w.Member("summary", f.summary);
  if (f.type == static_cast<uint8_t>(FrameType::kData)) {
    w.Member("first_index", f.first_index).Key("commands").BeginArray();
    for (const std::string& c : f.commands) w.String(c);
    w.EndArray();
  }
  if (IsCreditReport(f.type)) {
    w.Key("held").BeginArray();
    for (const auto& [first, end] : f.held) {
      w.BeginObject().Member("first_index", first).Member("end_index", end).EndObject();
    }
    w.EndArray();
  }
  w.EndObject();
  out_ += any_ ? ",\n    " : "\n    ";
  any_ = true;
  AppendIndented(out_, w.str(), 2);
}

void DecodedJsonStream::Finish(const StreamDecoder& decoder, const Status& end) {
  out_ += any_ ? "\n  ]" : "]";
  JsonWriter w;
  w.BeginObject();
  w.Member("commands", decoder.commands());
  CountersJson(w, decoder, Direction::kHostToMachine);
  CountersJson(w, decoder, Direction::kMachineToHost);
  w.Member("complete", end.ok());
  if (!end.ok()) w.Member("error", end.message());
  w.EndObject();
  // The members go on in the document's object: drop the writer's own opening brace.
  out_ += ',';
  out_.append(w.str(), 1);
  out_ += '\n';
}

RecordingDecoder::RecordingDecoder(const DecodeOptions& options, std::string& out)
    : options_(options), out_(out) {
  if (options_.json) json_.emplace(out_);
  sink_ = [this](const DecodedFrame& f) { OnFrame(f); };
}

void RecordingDecoder::OnFrame(const DecodedFrame& frame) {
  if (json_) {
    json_->Frame(frame);
  } else {
    AppendFrameText(frame, out_);
  }
}

bool RecordingDecoder::Feed(std::span<const uint8_t> block) {
  if (!stop_.ok()) return false;
  fed_ += block.size();
  if (options_.raw) {
    decoder_.Feed(Direction::kHostToMachine, Duration{0}, block, sink_);
    const uint64_t gap = decoder_.bytes_since_frame(Direction::kHostToMachine);
    if (gap > kRawCaptureMaxGapBytes) {
      stop_ = Status::DataError(fmt::format(
          "no link frame in the {} bytes from byte {} to byte {}: this is not a capture of a "
          "host's line (a host sends a frame at least every 2 s); decoding stopped",
          gap, fed_ - gap, fed_));
      return false;
    }
    return true;
  }
  parser_.Feed(block);
  while (std::optional<RecordPiece> piece = parser_.Next()) {
    decoder_.Feed(piece->direction, piece->offset, piece->bytes, sink_);
  }
  stop_ = parser_.error();
  return stop_.ok();
}

Status RecordingDecoder::Finish(const Status& input_error) {
  Status end = stop_;
  if (end.ok() && !input_error.ok()) {
    end = Status(input_error.code(),
                 fmt::format("{} (stopped after byte {})", input_error.message(), fed_));
  }
  if (end.ok() && !options_.raw) end = parser_.Finish();
  if (!end.ok() && decoder_.frames() > 0) {
    end = Status(end.code(),
                 fmt::format("{}; {} frames were decoded before that, the last whole one at {}",
                             end.message(), decoder_.frames(),
                             FormatRecordingTime(decoder_.last_frame_time())));
  }
  if (json_) {
    json_->Finish(decoder_, end);
  } else {
    AppendCountersText(decoder_, out_);
  }
  return end;
}

}  // namespace fdm::hwlink
