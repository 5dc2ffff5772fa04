#include "fdm/hwlink/diagnostics.h"

#include <fmt/format.h>

#include <chrono>
#include <iterator>

namespace fdm::hwlink {
namespace {

// Microseconds of a duration, for printing.
long long Us(Duration d) {
  return static_cast<long long>(std::chrono::duration_cast<std::chrono::microseconds>(d).count());
}

// Appends one "name value" line.
void Line(std::string& out, const char* name, uint64_t v) {
  fmt::format_to(std::back_inserter(out), "  {:<24} {}\n", name, v);
}

// Appends the frames of one log, one a line.
void AppendLog(std::string& out, const char* title, const FrameLog& log, TimePoint now) {
  out += std::string(title) + " (" + std::to_string(log.size()) + " frames, oldest first)\n";
  for (const FrameRecord& r : log.Snapshot()) {
    fmt::format_to(std::back_inserter(out), "  {:+12.6f}s {:<11} seq=0x{:04x} len={}\n",
                   static_cast<double>(Us(r.time - now)) / 1e6, FrameTypeName(r.type), r.seq,
                   r.payload_size);
  }
}

}  // namespace

void FrameLog::Add(const FrameRecord& r) { ring_[count_++ % kCapacity] = r; }

std::vector<FrameRecord> FrameLog::Snapshot() const {
  std::vector<FrameRecord> out;
  const size_t n = size();
  for (size_t i = count_ - n; i < count_; ++i) out.push_back(ring_[i % kCapacity]);
  return out;
}

void Diagnostics::SendFrame(TimePoint now, std::vector<uint8_t>& out, FrameType type, uint16_t seq,
                            std::span<const uint8_t> payload) {
  const size_t wire_size = AppendFrame(out, type, seq, payload);
  stats.frames_tx += 1;
  stats.bytes_tx += wire_size;
  sent.Add({now, type, seq, static_cast<uint16_t>(payload.size())});
}

void Diagnostics::OnReceived(TimePoint now, FrameType type, uint16_t seq, size_t payload_size) {
  stats.frames_rx += 1;
  received.Add({now, type, seq, static_cast<uint16_t>(payload_size)});
}

std::string Diagnostics::Dump(TimePoint now, const DecoderCounters& decoder,
                              const std::string& title) const {
  const LinkStats s = WithDecoderCounters(stats, decoder);
  std::string out = title + "\n";
  Line(out, "bytes sent", s.bytes_tx);
  Line(out, "bytes received", s.bytes_rx);
  Line(out, "frames sent", s.frames_tx);
  Line(out, "frames received", s.frames_rx);
  Line(out, "commands sent", s.commands_tx);
  Line(out, "retransmitted frames", s.retransmitted_frames);
  Line(out, "retransmitted commands", s.retransmitted_commands);
  Line(out, "timeouts", s.timeouts);
  Line(out, "fast retransmits", s.fast_retransmits);
  Line(out, "naks sent", s.naks_tx);
  Line(out, "naks received", s.naks_rx);
  Line(out, "crc errors", s.crc_errors);
  Line(out, "resyncs", s.resyncs);
  Line(out, "bytes skipped", s.bytes_skipped);
  Line(out, "unknown frames", s.unknown_frames);
  Line(out, "duplicate frames", s.duplicates);
  Line(out, "out-of-order frames", s.out_of_order);
  Line(out, "overflow drops", s.overflow_drops);
  Line(out, "link losses", s.link_losses);
  Line(out, "handshakes", s.handshakes);
  Line(out, "credits", s.credits);
  fmt::format_to(std::back_inserter(out), "  {:<24} {} srtt={}us rttvar={}us rto={}us\n", "rtt",
                 s.rtt_valid ? "measured" : "not measured", Us(s.srtt), Us(s.rttvar), Us(s.rto));
  AppendLog(out, "sent", sent, now);
  AppendLog(out, "received", received, now);
  return out;
}

LinkStats WithDecoderCounters(LinkStats stats, const DecoderCounters& decoder) {
  stats.crc_errors = decoder.crc_errors;
  stats.resyncs = decoder.resyncs;
  stats.bytes_skipped = decoder.bytes_skipped;
  return stats;
}

}  // namespace fdm::hwlink
