#include "fdm/hwlink/host_session.h"

#include <fmt/format.h>

#include <algorithm>
#include <utility>

namespace fdm::hwlink {
namespace {

// "1.0" from a version pair.
std::string Version(uint8_t major, uint8_t minor) {
  return std::to_string(major) + "." + std::to_string(minor);
}

}  // namespace

std::string_view HostStateName(HostState s) {
  switch (s) {
    case HostState::kHandshaking:
      return "handshaking";
    case HostState::kConnected:
      return "connected";
    case HostState::kRefused:
      return "refused";
    case HostState::kFailed:
      return "failed";
  }
  return "unknown";
}

HostSession::HostSession(const HostConfig& config)
    : cfg_(config),
      start_index_(config.start_index),
      store_begin_(config.start_index),
      next_index_(config.start_index),
      exec_known_(config.start_index),
      acked_(config.start_index),
      sent_next_(config.start_index),
      sent_high_(config.start_index),
      sent_max_(config.start_index),
      credit_limit_(config.start_index),
      cur_payload_(config.max_payload),
      payload_cap_(config.max_payload),
      rto_(config.rto_initial),
      hello_backoff_(config.hello_min),
      progress_reported_(config.start_index) {
  cfg_.min_payload = std::min(cfg_.min_payload, cfg_.max_payload);
  rto_ = std::clamp(rto_, cfg_.rto_min, cfg_.rto_max);
  diag_.stats.rto = rto_;
}

Result<uint64_t> HostSession::Submit(const Command& command) {
  if (state_ == HostState::kRefused || state_ == HostState::kFailed) {
    return Status::FailedPrecondition("the link is " + std::string(HostStateName(state_)));
  }
  if (abort_pending_) return Status::FailedPrecondition("an abort is in progress");
  std::vector<uint8_t> bytes;
  FDM_RETURN_IF_ERROR(EncodeCommand(command, bytes));
  store_.push_back(std::move(bytes));
  const uint64_t index = next_index_++;
  AdvanceExec(exec_known_);  // below what the machine executed (a resumed checkpoint): done
  return index;
}

Status HostSession::SendUrgent(UrgentOp op) {
  if (state_ == HostState::kRefused || state_ == HostState::kFailed) {
    return Status::FailedPrecondition("the link is " + std::string(HostStateName(state_)));
  }
  urgent_queue_.push_back(op);
  if (op == UrgentOp::kAbort) abort_pending_ = true;
  if (!urgent_inflight_) urgent_due_ = true;
  return Status::Ok();
}

void HostSession::OnTransportUp(TimePoint now) {
  transport_up_ = true;
  decoder_.Reset();
  if (state_ == HostState::kHandshaking || state_ == HostState::kConnected) EnterHandshake(now);
}

void HostSession::OnTransportDown(TimePoint now) {
  transport_up_ = false;
  decoder_.Reset();
  if (state_ == HostState::kConnected) {
    diag_.stats.link_losses += 1;
    Emit(HostEvent::Kind::kLinkLost, "the device went away");
    EnterHandshake(now);
  }
}

void HostSession::EnterHandshake(TimePoint now) {
  state_ = HostState::kHandshaking;
  DropInFlight();
  next_ping_ = kNever;
  ping_outstanding_ = ping_due_ = false;
  urgent_inflight_ = false;
  urgent_deadline_ = kNever;
  hello_due_ = true;
  hello_backoff_ = cfg_.hello_min;
  next_hello_ = now;
}

void HostSession::OnBytes(std::span<const uint8_t> bytes, TimePoint now) {
  diag_.stats.bytes_rx += bytes.size();
  decoder_.Feed(bytes);
  while (auto frame = decoder_.Next()) HandleFrame(*frame, now);
  if (exec_known_ != progress_reported_) {
    progress_reported_ = exec_known_;
    Emit(HostEvent::Kind::kProgress);
  }
}

void HostSession::HandleFrame(const FrameView& f, TimePoint now) {
  diag_.OnReceived(now, f.type, f.seq, f.payload.size());
  if (state_ == HostState::kRefused || state_ == HostState::kFailed) return;
  last_rx_ = now;
  const bool connected = state_ == HostState::kConnected;
  CreditReport report;
  switch (f.type) {
    case FrameType::kHelloReply:
      HandleHelloReply(f, now);
      return;
    case FrameType::kAck:
    case FrameType::kNak:
      if (connected && DecodeAckPayload(f.payload, f.seq, report)) {
        HandleCredit(report, now, f.type == FrameType::kNak);
        return;
      }
      break;
    case FrameType::kPong:
      if (connected) return HandlePong(f, now);
      break;
    case FrameType::kUrgentAck:
      if (connected) return HandleUrgentAck(f);
      break;
    case FrameType::kFault:
      return HandleFault(f);
    case FrameType::kReport:
      if (connected && report_next_) return HandleReport(f);
      break;
    default:
      break;
  }
  diag_.stats.unknown_frames += 1;
}

void HostSession::HandleHelloReply(const FrameView& f, TimePoint now) {
  if (state_ != HostState::kHandshaking) return;  // a late duplicate
  HelloReply reply;
  uint8_t major = 0, minor = 0;
  if (!DecodePayload(f.payload, reply)) {
    // A machine of another major version may lay out the rest differently; its version
    // bytes never move, so the refusal can still name it.
    if (PeekVersion(f.payload, major, minor) && major != cfg_.major) {
      reply.major = major;
      reply.minor = minor;
      reply.accepted = false;
      reply.nonce = cfg_.nonce;
    } else {
      diag_.stats.unknown_frames += 1;
      return;
    }
  }
  if (reply.nonce != cfg_.nonce) return;  // answers an older host's HELLO
  if (reply.major != cfg_.major || !reply.accepted) {
    Refuse("the machine speaks link protocol " + Version(reply.major, reply.minor) +
           " and this host speaks " + Version(cfg_.major, cfg_.minor) +
           (reply.major != cfg_.major ? ": the major versions differ, so the link is refused"
                                      : ": the machine refused the handshake"));
    return;
  }
  ApplyHandshake(reply, now);
}

void HostSession::ApplyHandshake(const HelloReply& reply, TimePoint now) {
  const uint64_t exec = reply.exec_next, recv = reply.recv_next;
  if (exec > recv || recv - exec > reply.capacity) {
    return Fail("the machine reports inconsistent indices (executed below " + std::to_string(exec) +
                ", received below " + std::to_string(recv) + ", capacity " +
                std::to_string(reply.capacity) + ")");
  }
  if (reply.units != kUnitsMicrometres) {
    return Fail("the machine reports unit code " + std::to_string(reply.units) +
                ", but this host sends integer micrometres (unit code 0): the link is refused");
  }
  if (ever_connected_ && exec < exec_known_) {
    return Fail("the machine reports commands below " + std::to_string(exec) +
                " executed, but it had reported " + std::to_string(exec_known_) +
                ": it restarted or lost its state, so the session cannot resume");
  }
  if (recv < store_begin_) {
    return Fail("the machine expects command " + std::to_string(recv) +
                " next, but this host holds commands from " + std::to_string(store_begin_) +
                " on: it cannot resume there");
  }
  if (!ever_connected_ && !cfg_.resume_checkpoint && !NumberNewProgram(reply)) return;
  machine_ = reply;
  ever_connected_ = true;
  state_ = HostState::kConnected;
  diag_.stats.handshakes += 1;
  // Resume: everything below recv is in the machine's buffer or done; send from there.
  exec_known_ = exec;
  acked_ = sent_next_ = sent_high_ = recv;
  credit_limit_ = exec + reply.capacity;
  diag_.stats.credits = static_cast<uint32_t>(credit_limit_ - recv);
  AdvanceExec(exec);
  payload_cap_ = std::clamp<size_t>(reply.max_payload, cfg_.min_payload, cfg_.max_payload);
  UpdatePayloadLimit();
  ResumeUrgent(reply.urgent_next);
  // Reports are read from the machine's next number at the first handshake on; a machine whose
  // numbers went back (it restarted) is read from its new next number.
  if (cfg_.minor >= 2 && reply.reports_end &&
      (!report_next_ || *report_next_ > *reply.reports_end)) {
    report_next_ = *reply.reports_end;
    reports_end_ = *reply.reports_end;
    reports_end_exec_ = exec;
  }
  next_ping_ = now + cfg_.heartbeat_interval;
  HostEvent e{HostEvent::Kind::kConnected, exec, recv, reply.machine_id, {}, {}};
  events_.push_back(std::move(e));
}

bool HostSession::NumberNewProgram(const HelloReply& reply) {
  // A new program is numbered from max(base, recv_next): an idle machine below the base adopts
  // it, and a program not yet numbered moves up to the machine's indices. Commands numbered below
  // them would be taken as done and never run.
  const uint64_t recv = reply.recv_next;
  if (recv <= start_index_) return true;
  if (next_index_ == start_index_) {
    start_index_ = store_begin_ = next_index_ = exec_known_ = recv;
    acked_ = sent_next_ = sent_high_ = sent_max_ = credit_limit_ = progress_reported_ = recv;
    return true;
  }
  Fail("this is a new program numbered from " + std::to_string(start_index_) +
       ", but the machine has received every command below " + std::to_string(recv) +
       ": a new program must start at or above the machine's index, or it would be taken as "
       "done and never run (start the host at " +
       std::to_string(recv) + ", or resume from a checkpoint if the machine holds this program)");
  return false;
}

void HostSession::ResumeUrgent(uint16_t machine_next) {
  // Urgent numbering survives handshakes. An operation the machine already carried out (its
  // URGENT_ACK was lost) goes again under its number and is answered without being redone.
  const bool applied = urgent_sent_ && machine_next == static_cast<uint16_t>(urgent_seq_ + 1);
  if (!applied) {
    urgent_seq_ = machine_next;
    urgent_sent_ = false;
  }
  urgent_due_ = !urgent_queue_.empty();
}

void HostSession::HandleCredit(const CreditReport& report, TimePoint now, bool nak) {
  const uint64_t recv = WidenIndex(acked_, report.recv_lo);
  if (recv < acked_ || recv > sent_high_) return;  // stale, or not something we sent
  diag_.stats.naks_rx += nak ? 1 : 0;
  // exec <= recv and recv - exec <= capacity < 32768, so the masked delta is exact; a report
  // that breaks this is corrupt and its executed index is ignored.
  const uint16_t behind = static_cast<uint16_t>(report.recv_lo - report.exec_lo);
  const uint64_t exec = behind <= machine_.capacity && behind <= recv ? recv - behind : 0;
  AdvanceAck(recv, now);
  AdvanceExec(std::max(exec, exec_known_));
  credit_limit_ = std::max(credit_limit_, recv + report.free);
  diag_.stats.credits = report.free;
  MarkSacked(report, recv);
  if (machine_.minor >= 1) {
    // Every frame sent before one that arrived and not itself arrived is lost (the line is
    // FIFO), whether an ACK, a NAK or a PONG says so.
    if (ResendOvertaken() || !nak || frames_.empty()) return;
    bool held = false;
    for (const InFlight& fr : frames_) held = held || fr.sacked;
    if (held) return;
    // A NAK naming no run (the frame behind the gap was not kept): the first frame is lost,
    // unless it was sent again within one smoothed RTT.
    const Duration guard = have_rtt_ ? srtt_ : cfg_.rto_min;
    return OnLoss(frames_.front().end, now - guard);
  }
  if (!nak || frames_.empty()) return;
  // Several frames behind a lost one each draw a NAK: rewind once per loss, not per NAK.
  const Duration guard = have_rtt_ ? srtt_ : cfg_.rto_min;
  if (last_nak_index_ == acked_ && now - last_nak_time_ < guard) return;
  last_nak_index_ = acked_;
  last_nak_time_ = now;
  diag_.stats.fast_retransmits += 1;
  Rewind(/*timeout=*/false);
}

void HostSession::AdvanceAck(uint64_t recv, TimePoint now) {
  if (recv <= acked_) return;
  acked_ = recv;
  // One sample, from the frame that held the old acknowledged index, if it was sent once and not
  // held beyond a gap (Karn's rule; a frame behind a gap is acknowledged only when the gap fills).
  bool sampled = false;
  while (!frames_.empty() && frames_.front().end <= acked_) {
    InFlight& fr = frames_.front();
    if (!sampled && !fr.retransmission && !fr.sacked) SampleRtt(now - fr.sent);
    sampled = true;
    Delivered(fr);
    inflight_bytes_ -= fr.wire_bytes;
    frames_.pop_front();
  }
  if (sent_next_ < acked_) sent_next_ = acked_;  // acked beyond a rewind: skip those
  rtx_deadline_ = frames_.empty() ? kNever : now + rto_;
  ArmProbe(now);
}

void HostSession::Delivered(InFlight& fr) {
  if (!fr.counted) loss_.Delivered(fr.wire_bytes);
  fr.counted = true;
  if (!fr.guessed) delivered_xmit_ = std::max(delivered_xmit_, fr.xmit);
  UpdatePayloadLimit();
}

void HostSession::CountLost(InFlight& fr) {
  if (!fr.counted) loss_.Lost(fr.wire_bytes);
  fr.counted = true;
  UpdatePayloadLimit();
}

bool HostSession::ResendOvertaken() {
  bool any = false;
  for (InFlight& fr : frames_) {
    if (fr.sacked || fr.resend || fr.xmit >= delivered_xmit_) continue;
    fr.resend = true;
    fr.guessed = false;
    CountLost(fr);
    any = true;
  }
  diag_.stats.fast_retransmits += any ? 1 : 0;
  return any;
}

void HostSession::UpdatePayloadLimit() {
  cur_payload_ = std::clamp<size_t>(loss_.BestPayload(), cfg_.min_payload, payload_cap_);
}

uint64_t HostSession::FrameEnd(uint64_t first, uint64_t limit) const {
  size_t bytes = 0;
  uint64_t i = first;
  for (; i < limit; ++i) {
    const size_t n = store_[i - store_begin_].size();
    if (bytes > 0 && bytes + n > cur_payload_) {
      // The limit is the best size rounded down; the command that crosses it goes in when the
      // larger frame carries more payload per byte sent (and fits the machine's maximum).
      if (bytes + n <= payload_cap_ && loss_.Goodput(bytes + n) > loss_.Goodput(bytes)) ++i;
      break;
    }
    bytes += n;
  }
  return i;
}

void HostSession::AdvanceExec(uint64_t exec) {
  if (exec > exec_known_) exec_known_ = exec;
  const uint64_t drop_to = std::min(exec_known_, next_index_);
  while (store_begin_ < drop_to) {
    store_.pop_front();
    ++store_begin_;
  }
}

void HostSession::HandlePong(const FrameView& f, TimePoint now) {
  CreditReport report;
  std::optional<PongStatus> status;
  if (!DecodePongPayload(f.payload, report, cfg_.minor >= 2 ? &status : nullptr)) {
    diag_.stats.unknown_frames += 1;
    return;
  }
  const bool answers_ping = ping_outstanding_ && f.seq == ping_token_;
  if (answers_ping) {
    ping_outstanding_ = false;
    SampleRtt(now - ping_sent_);
  }
  HandleCredit(report, now, /*nak=*/false);
  // Everything sent before the PING has reached the machine or is lost: a loss, resend.
  if (answers_ping && ping_mark_ > acked_ && !frames_.empty()) {
    if (machine_.minor >= 1) {
      // Unless the runs reported are as many as fit (more may be held beyond them).
      if (report.sack.size() < kMaxSackRanges) {
        delivered_xmit_ = std::max(delivered_xmit_, ping_xmit_);
        ResendOvertaken();
      }
    } else {
      diag_.stats.fast_retransmits += 1;
      Rewind(/*timeout=*/false);
    }
  }
  if (answers_ping) ping_mark_ = 0;
  if (status) HandlePongStatus(*status, exec_known_);
}

void HostSession::HandlePongStatus(const PongStatus& status, uint64_t exec) {
  if (!plate_reported_ || status.plate != plate_) {
    plate_reported_ = true;
    plate_ = status.plate;
    HostEvent e{HostEvent::Kind::kPlate, exec_known_, acked_, {}, {}, {}};
    e.plate = plate_;
    events_.push_back(std::move(e));
  }
  if (!report_next_) return;  // a status before any 1.2 handshake: nothing to read from
  if (*report_next_ < status.reports_begin) {
    Emit(HostEvent::Kind::kReportsLost,
         "the machine dropped reports " + std::to_string(*report_next_) + " to " +
             std::to_string(status.reports_begin - 1) + " before this host read them");
    report_next_ = status.reports_begin;
  }
  reports_end_ = status.reports_end;
  reports_end_exec_ = exec;
}

void HostSession::HandleReport(const FrameView& f) {
  MachineReport report;
  if (!DecodePayload(f.payload, report)) {
    diag_.stats.unknown_frames += 1;
    return;
  }
  // In number order only: one after a lost one comes again with the next PONG.
  if (report.number != *report_next_) return;
  ++*report_next_;
  reports_end_ = std::max(reports_end_, *report_next_);
  HostEvent e{HostEvent::Kind::kReport, exec_known_, acked_, {}, {}, {}};
  e.report = report;
  events_.push_back(std::move(e));
}

void HostSession::ArmProbe(TimePoint now) {
  // TCP's tail-loss probe timeout: two smoothed RTTs, sooner than the retransmission timeout.
  const Duration pto =
      have_rtt_ ? std::max<Duration>(2 * srtt_, std::chrono::milliseconds(1)) : rto_;
  probe_deadline_ = frames_.empty() || pto >= rto_ ? kNever : now + pto;
}

void HostSession::HandleUrgentAck(const FrameView& f) {
  UrgentAck ack;
  if (!DecodePayload(f.payload, ack)) {
    diag_.stats.unknown_frames += 1;
    return;
  }
  if (!urgent_inflight_ || f.seq != urgent_seq_ || ack.op != urgent_queue_.front()) return;
  urgent_queue_.pop_front();
  urgent_inflight_ = urgent_sent_ = false;
  urgent_deadline_ = kNever;
  ++urgent_seq_;
  urgent_due_ = !urgent_queue_.empty();
  if (ack.op == UrgentOp::kResume || ack.op == UrgentOp::kAbort) hold_from_ = UINT64_MAX;
  if (ack.op == UrgentOp::kAbort) FinishAbort(ack);
  if (state_ != HostState::kConnected) return;
  HostEvent e{HostEvent::Kind::kUrgentDone, ack.exec_next, ack.recv_next, {}, {}, ack};
  events_.push_back(std::move(e));
}

void HostSession::FinishAbort(const UrgentAck& ack) {
  // The machine retired [retired_from, recv_next): those commands never run and their indices
  // are never used again; the next command submitted takes recv_next.
  abort_pending_ = std::find(urgent_queue_.begin(), urgent_queue_.end(), UrgentOp::kAbort) !=
                   urgent_queue_.end();
  const uint64_t b = ack.recv_next;
  if (ack.exec_next != b || b < std::max(sent_max_, exec_known_)) {
    return Fail("the machine answered ABORT with executed below " + std::to_string(ack.exec_next) +
                " and received below " + std::to_string(b) + ", but this host sent up to " +
                std::to_string(sent_max_) + ": the indices cannot be reconciled");
  }
  const uint64_t first_discarded = std::clamp(ack.retired_from, exec_known_, b);
  store_.clear();
  store_begin_ = next_index_ = exec_known_ = b;
  DropInFlight();
  acked_ = sent_next_ = sent_high_ = sent_max_ = b;
  credit_limit_ = b + ack.free;
  HostEvent ev{HostEvent::Kind::kAborted, first_discarded, b, {}, {}, ack};
  events_.push_back(std::move(ev));
}

void HostSession::HandleFault(const FrameView& f) {
  FaultReport report;
  if (!DecodePayload(f.payload, report)) {
    diag_.stats.unknown_frames += 1;
    return;
  }
  // The machine repeats an active fault with every PONG; report each fault number once.
  if (have_fault_seq_ && f.seq == last_fault_seq_) return;
  have_fault_seq_ = true;
  last_fault_seq_ = f.seq;
  if (report.code == FaultCode::kInvalidCommand && report.index >= acked_ &&
      report.index < sent_max_) {
    // Resending the refused command would be refused again: hold it until RESUME or ABORT.
    hold_from_ = report.index;
    if (sent_next_ > hold_from_) DropInFlight();
  }
  HostEvent e{HostEvent::Kind::kFault, report.index, 0, report.message, report, {}};
  events_.push_back(std::move(e));
}

void HostSession::DropInFlight() {
  diag_.stats.retransmitted_frames += frames_.size();
  frames_.clear();
  inflight_bytes_ = 0;
  sent_next_ = acked_;
  rtx_deadline_ = kNever;
  probe_deadline_ = kNever;
  ping_mark_ = 0;
}

void HostSession::Rewind(bool timeout) {
  // Go back N: everything after the last acknowledged command is sent again. The first frame
  // is lost; what became of the others is unknown.
  if (!frames_.empty()) CountLost(frames_.front());
  DropInFlight();
  if (timeout) {
    diag_.stats.timeouts += 1;
    rto_ = std::min(rto_ * 2, cfg_.rto_max);
    diag_.stats.rto = rto_;
  }
}

void HostSession::MarkSacked(const CreditReport& report, uint64_t recv) {
  for (const SackRange& r : report.sack) {
    const uint64_t begin = WidenIndex(recv, r.begin_lo), end = WidenIndex(recv, r.end_lo);
    if (begin <= recv || end <= begin) continue;  // corrupt or stale
    for (InFlight& fr : frames_) {
      if (fr.sacked || fr.first < begin || fr.end > end) continue;
      fr.sacked = true;
      fr.resend = false;  // resent on a guess, but the first copy arrived
      Delivered(fr);
    }
  }
}

void HostSession::OnLoss(uint64_t below, TimePoint sent_before) {
  bool any = false;
  for (InFlight& fr : frames_) {
    if (fr.first >= below) break;
    if (fr.sacked || fr.resend || (fr.selectively_resent && fr.sent > sent_before)) continue;
    fr.resend = true;
    fr.guessed = true;
    CountLost(fr);
    any = true;
  }
  diag_.stats.fast_retransmits += any ? 1 : 0;
}

void HostSession::AppendResends(TimePoint now, std::vector<uint8_t>& out) {
  for (size_t k = 0; k < frames_.size(); ++k) {
    if (!frames_[k].resend) continue;
    const uint64_t first = std::max(frames_[k].first, acked_);
    // A frame cut for a cleaner line goes again in frames of the current size.
    const uint64_t end = FrameEnd(first, frames_[k].end);
    if (end < frames_[k].end && frames_.size() < cfg_.max_frames_in_flight) {
      InFlight rest = frames_[k];
      rest.first = end;
      rest.wire_bytes = 0;
      frames_[k].end = end;
      frames_.insert(frames_.begin() + static_cast<std::ptrdiff_t>(k) + 1, rest);
    }
    InFlight& fr = frames_[k];
    const size_t wire = SendCommands(now, out, first, fr.end);
    inflight_bytes_ = inflight_bytes_ - fr.wire_bytes + wire;
    fr.wire_bytes = wire;
    fr.sent = now;
    fr.xmit = ++xmit_count_;
    fr.counted = false;
    fr.retransmission = fr.selectively_resent = true;
    fr.resend = false;
    diag_.stats.retransmitted_frames += 1;
    diag_.stats.retransmitted_commands += fr.end - first;
    ArmProbe(now);  // the resend may be lost too: probe 2 SRTT after the last frame sent
  }
}

size_t HostSession::SendCommands(TimePoint now, std::vector<uint8_t>& out, uint64_t first,
                                 uint64_t end) {
  std::vector<uint8_t> payload;
  for (uint64_t i = first; i < end; ++i) {
    const std::vector<uint8_t>& cmd = store_[i - store_begin_];
    payload.insert(payload.end(), cmd.begin(), cmd.end());
  }
  const size_t before = out.size();
  Send(now, out, FrameType::kData, WireIndex(first), payload);
  diag_.stats.data_frames_tx += 1;
  return out.size() - before;
}

void HostSession::SampleRtt(Duration rtt) {
  // RFC 6298 section 2, with the clock granularity taken as zero.
  if (!have_rtt_) {
    srtt_ = rtt;
    rttvar_ = rtt / 2;
    have_rtt_ = true;
  } else {
    const Duration err = srtt_ > rtt ? srtt_ - rtt : rtt - srtt_;
    rttvar_ = (3 * rttvar_ + err) / 4;
    srtt_ = (7 * srtt_ + rtt) / 8;
  }
  rto_ = std::clamp(srtt_ + 4 * rttvar_, cfg_.rto_min, cfg_.rto_max);
  diag_.stats.srtt = srtt_;
  diag_.stats.rttvar = rttvar_;
  diag_.stats.rto = rto_;
  diag_.stats.rtt_valid = true;
}

void HostSession::Refuse(std::string message) {
  state_ = HostState::kRefused;
  Emit(HostEvent::Kind::kRefused, std::move(message));
}

void HostSession::Fail(std::string message) {
  state_ = HostState::kFailed;
  Emit(HostEvent::Kind::kFailed, std::move(message));
}

void HostSession::OnTimer(TimePoint now) {
  if (state_ == HostState::kHandshaking) {
    if (now >= next_hello_) hello_due_ = true;
    return;
  }
  if (state_ != HostState::kConnected) return;
  if (now - last_rx_ >= cfg_.link_timeout) {
    diag_.stats.link_losses += 1;
    Emit(HostEvent::Kind::kLinkLost, "no frame from the machine for the link timeout");
    EnterHandshake(now);
    return;
  }
  if (now >= rtx_deadline_) {
    if (machine_.minor >= 1) {
      // Selective: every frame the machine does not hold that went out a whole RTO ago goes
      // again; a frame sent since (a resend) is given its own RTO.
      TimePoint oldest = kNever;
      bool any = false;
      for (InFlight& fr : frames_) {
        if (fr.sacked || fr.resend) continue;
        if (now - fr.sent < rto_) {
          oldest = std::min(oldest, fr.sent);
          continue;
        }
        fr.resend = fr.guessed = any = true;
        CountLost(fr);
      }
      if (any) {
        diag_.stats.timeouts += 1;
        rto_ = std::min(rto_ * 2, cfg_.rto_max);
        diag_.stats.rto = rto_;
      }
      rtx_deadline_ = any || oldest == kNever ? now + rto_ : oldest + rto_;
    } else {
      Rewind(/*timeout=*/true);
    }
  }
  if (now >= next_ping_) ping_due_ = true;
  if (now >= probe_deadline_) {
    probe_deadline_ = kNever;
    ping_due_ = true;  // a probe; a newer token supersedes an unanswered PING
  }
  if (urgent_inflight_ && now >= urgent_deadline_) urgent_due_ = true;
}

TimePoint HostSession::NextDeadline() const {
  if (state_ == HostState::kHandshaking) return hello_due_ ? kNever : next_hello_;
  if (state_ != HostState::kConnected) return kNever;
  TimePoint t = last_rx_ + cfg_.link_timeout;
  t = std::min(t, rtx_deadline_);
  t = std::min(t, probe_deadline_);
  if (!ping_due_) t = std::min(t, next_ping_);
  if (urgent_inflight_ && !urgent_due_) t = std::min(t, urgent_deadline_);
  return t;
}

void HostSession::TakeOutbox(TimePoint now, std::vector<uint8_t>& out) {
  if (!transport_up_) return;
  if (state_ == HostState::kHandshaking) {
    if (hello_due_) AppendHello(now, out);
    return;
  }
  if (state_ != HostState::kConnected) return;
  if (ping_due_) AppendPing(now, out);
  if (urgent_due_ && !urgent_queue_.empty()) AppendUrgent(now, out);
  // No DATA while an abort is pending: it would land behind the abort and survive it.
  if (!abort_pending_) AppendData(now, out);
}

void HostSession::AppendHello(TimePoint now, std::vector<uint8_t>& out) {
  Hello hello{cfg_.major, cfg_.minor, cfg_.nonce, store_begin_,
              !ever_connected_ && !cfg_.resume_checkpoint};
  Send(now, out, FrameType::kHello, 0, EncodePayload(hello));
  hello_due_ = false;
  next_hello_ = now + hello_backoff_;
  hello_backoff_ = std::min(hello_backoff_ * 2, cfg_.hello_max);
}

void HostSession::AppendPing(TimePoint now, std::vector<uint8_t>& out) {
  ++ping_token_;
  PingRequest req;
  if (machine_.minor >= 2 && cfg_.minor >= 2) req.report_next = report_next_;
  Send(now, out, FrameType::kPing, ping_token_, EncodePayload(req));
  ping_sent_ = now;
  ping_mark_ = sent_next_;
  ping_xmit_ = ++xmit_count_;
  ping_outstanding_ = true;
  ping_due_ = false;
  next_ping_ = now + cfg_.heartbeat_interval;
}

void HostSession::AppendUrgent(TimePoint now, std::vector<uint8_t>& out) {
  // An abort retires every index the host ever put on the wire, so none is used twice.
  UrgentRequest req{urgent_queue_.front(), std::max(sent_max_, acked_)};
  Send(now, out, FrameType::kUrgent, urgent_seq_, EncodePayload(req));
  diag_.stats.urgent_tx += 1;
  urgent_inflight_ = urgent_sent_ = true;
  urgent_due_ = false;
  urgent_deadline_ = now + rto_;
}

void HostSession::AppendData(TimePoint now, std::vector<uint8_t>& out) {
  AppendResends(now, out);
  if (frames_.size() >= cfg_.max_frames_in_flight) return;  // window full
  const uint64_t first = sent_next_;
  const uint64_t limit = std::min({next_index_, credit_limit_, hold_from_});
  if (first >= limit) return;  // nothing to send, or no credits
  const uint64_t i = FrameEnd(first, limit);
  size_t bytes = 0;
  for (uint64_t k = first; k < i; ++k) bytes += store_[k - store_begin_].size();
  // Nagle's rule: while frames are in flight, a small frame waits for the acknowledgement
  // (which brings more credits), so that a slow machine does not cause a stream of tiny frames.
  if (i == limit && !frames_.empty() && bytes < cur_payload_ / 2) return;
  const size_t wire = SendCommands(now, out, first, i);
  const uint64_t fresh_from = std::max(first, sent_high_);
  LinkStats& s = diag_.stats;
  s.commands_tx += i > fresh_from ? i - fresh_from : 0;
  s.retransmitted_commands += std::min(i, sent_high_) - first;
  for (uint64_t k = fresh_from; k < i; ++k) s.payload_bytes_tx += store_[k - store_begin_].size();
  frames_.push_back({first, i, wire, now, ++xmit_count_, first < sent_high_});
  inflight_bytes_ += wire;
  sent_next_ = i;
  sent_high_ = std::max(sent_high_, i);
  sent_max_ = std::max(sent_max_, i);
  if (rtx_deadline_ == kNever) rtx_deadline_ = now + rto_;
  ArmProbe(now);  // late is 2 SRTT after the latest frame sent
}

void HostSession::Send(TimePoint now, std::vector<uint8_t>& out, FrameType type, uint16_t seq,
                       std::span<const uint8_t> payload) {
  diag_.SendFrame(now, out, type, seq, payload);
}

void HostSession::Emit(HostEvent::Kind kind, std::string message) {
  HostEvent e{kind, exec_known_, acked_, std::move(message), {}, {}};
  events_.push_back(std::move(e));
}

std::vector<HostEvent> HostSession::TakeEvents() { return std::exchange(events_, {}); }

LinkStats HostSession::stats() const {
  return WithDecoderCounters(diag_.stats, decoder_.counters());
}

std::string HostSession::DumpDiagnostics(TimePoint now) const {
  return diag_.Dump(
      now, decoder_.counters(),
      fmt::format("host link: {}, executed < {}, acked < {}, sent < {}, "
                  "submitted < {}",
                  HostStateName(state_), exec_known_, acked_, sent_next_, next_index_));
}

Status HostSession::CheckInvariants() const {
  auto bad = [](const char* what) { return Status::Internal(std::string("host: ") + what); };
  if (store_.size() != next_index_ - store_begin_) return bad("store size != submitted - begin");
  if (store_begin_ < start_index_ || store_begin_ > next_index_) return bad("store begin range");
  if (store_begin_ > std::max(exec_known_, start_index_)) return bad("store lost a command");
  if (store_begin_ < std::min(exec_known_, next_index_)) return bad("executed command kept");
  if (!(exec_known_ <= acked_ && acked_ <= sent_next_ && sent_next_ <= sent_high_)) {
    return bad("exec <= acked <= sent <= sent_high");
  }
  if (sent_max_ > next_index_) return bad("sent beyond what was submitted");
  if (state_ == HostState::kConnected && sent_next_ > std::max(credit_limit_, acked_)) {
    return bad("sent beyond the machine's credits");
  }
  if (frames_.size() > cfg_.max_frames_in_flight) return bad("window exceeded");
  if (frames_.empty() != (rtx_deadline_ == kNever) && state_ == HostState::kConnected) {
    return bad("retransmit timer armed exactly when frames are in flight");
  }
  size_t bytes = 0;
  for (size_t k = 0; k < frames_.size(); ++k) {
    bytes += frames_[k].wire_bytes;
    if (k + 1 < frames_.size() && frames_[k].end != frames_[k + 1].first) {
      return bad("frames in flight not contiguous");
    }
  }
  if (bytes != inflight_bytes_) return bad("in-flight bytes != sum of frames");
  if (frames_.empty() ? sent_next_ != acked_
                      : (frames_.front().first > acked_ || frames_.front().end <= acked_ ||
                         frames_.back().end != sent_next_)) {
    return bad("frames in flight do not cover [acked, sent)");
  }
  if (state_ == HostState::kHandshaking && !frames_.empty()) return bad("frames while handshaking");
  if (!frames_.empty() && frames_.front().sacked) return bad("the first frame in flight sacked");
  if (rto_ < cfg_.rto_min || rto_ > cfg_.rto_max) return bad("rto out of bounds");
  if (cur_payload_ < cfg_.min_payload || cur_payload_ > payload_cap_ ||
      payload_cap_ > cfg_.max_payload) {
    return bad("payload limit out of bounds");
  }
  if (urgent_inflight_ && urgent_queue_.empty()) return bad("urgent in flight without a queue");
  const bool abort_queued = std::find(urgent_queue_.begin(), urgent_queue_.end(),
                                      UrgentOp::kAbort) != urgent_queue_.end();
  if (abort_queued != abort_pending_) return bad("abort_pending != abort queued");
  return Status::Ok();
}

}  // namespace fdm::hwlink
