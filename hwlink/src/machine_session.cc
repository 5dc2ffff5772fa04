#include "fdm/hwlink/machine_session.h"

#include <fmt/format.h>

#include <algorithm>
#include <utility>

namespace fdm::hwlink {
namespace {

std::string Version(uint8_t major, uint8_t minor) {
  return std::to_string(major) + "." + std::to_string(minor);
}

}  // namespace

MachineSession::MachineSession(const MachineConfig& config)
    : cfg_(config),
      exec_next_(config.first_index),
      recv_next_(config.first_index),
      reported_limit_(config.first_index + config.capacity) {
  cfg_.capacity = std::clamp<uint16_t>(cfg_.capacity, 1, 16384);
  reported_limit_ = cfg_.first_index + cfg_.capacity;
  credit_batch_ =
      cfg_.credit_batch ? cfg_.credit_batch : static_cast<uint16_t>(std::max(1, cfg_.capacity / 4));
}

void MachineSession::OnTransportUp(TimePoint now) {
  transport_up_ = true;
  decoder_.Reset();
  (void)now;
}

void MachineSession::OnTransportDown(TimePoint now) {
  transport_up_ = false;
  decoder_.Reset();
  (void)now;
}

void MachineSession::OnBytes(std::span<const uint8_t> bytes, TimePoint now) {
  diag_.stats.bytes_rx += bytes.size();
  decoder_.Feed(bytes);
  while (auto frame = decoder_.Next()) HandleFrame(*frame, now);
}

void MachineSession::HandleFrame(const FrameView& f, TimePoint now) {
  diag_.OnReceived(now, f.type, f.seq, f.payload.size());
  last_rx_ = now;
  link_alive_ = true;
  switch (f.type) {
    case FrameType::kHello:
      return HandleHello(f);
    case FrameType::kData:
      if (linked_) return HandleData(f, now);
      break;
    case FrameType::kUrgent:
      if (linked_) return HandleUrgent(f);
      break;
    case FrameType::kPing:
      if (linked_) {
        pong_due_ = f.seq;
        if (fault_) fault_due_ = true;  // repeated until the host clears it
        PingRequest req;
        DecodePayload(f.payload, req);
        if (cfg_.minor >= 2) reports_due_from_ = req.report_next;
        return;
      }
      break;
    default:
      break;
  }
  diag_.stats.unknown_frames += 1;
}

void MachineSession::HandleHello(const FrameView& f) {
  Hello hello;
  if (!DecodePayload(f.payload, hello)) {
    uint8_t major = 0, minor = 0;
    if (!PeekVersion(f.payload, major, minor)) {
      diag_.stats.unknown_frames += 1;
      return;
    }
    hello.major = major;  // another layout: enough to refuse by name
    hello.minor = minor;
  }
  host_nonce_ = hello.nonce;
  if (hello.major != cfg_.major) {
    linked_ = false;
    hello_reply_due_ = false;
    events_.push_back({MachineEvent::Kind::kRefused, UrgentOp::kStatus, 0,
                       "the host speaks link protocol " + Version(hello.major, hello.minor) +
                           " and this machine speaks " + Version(cfg_.major, cfg_.minor)});
    return;
  }
  // An idle machine adopts a new program that starts numbering later; indices only move
  // forward. A reconnecting host never rebases, so it sees a machine that lost its state.
  if (hello.new_program && queue_.empty() && hello.base > recv_next_) {
    exec_next_ = recv_next_ = hello.base;
    reported_limit_ = exec_next_ + cfg_.capacity;
    events_.push_back({MachineEvent::Kind::kRebased, UrgentOp::kStatus, hello.base, {}});
  }
  kept_.clear();  // the host resends from recv_next
  linked_ = true;
  hello_reply_due_ = true;  // urgent numbering is kept: a repeat is never carried out again
  reports_sent_end_ = 0;    // the new host's place decides what it is sent
  last_report_ask_.reset();
  nak_index_ = UINT64_MAX;
  diag_.stats.handshakes += 1;
  events_.push_back({MachineEvent::Kind::kConnected, UrgentOp::kStatus, recv_next_, {}});
}

void MachineSession::HandleData(const FrameView& f, TimePoint now) {
  const uint64_t first = WidenIndex(recv_next_, f.seq);
  if (first > recv_next_) {
    diag_.stats.out_of_order += 1;
    KeepBeyondGap(f.payload, first);
    return HandleGap(now);
  }
  // Decode up to the first malformed command: the ones before it are good and are kept; the
  // ones after it cannot be found (its length is unknown).
  std::vector<Command> commands;
  std::optional<Status> malformed;
  for (size_t pos = 0; pos < f.payload.size();) {
    Command c;
    Result<size_t> used = DecodeCommand(f.payload.subspan(pos), c);
    if (!used) {
      malformed = used.error();
      break;
    }
    pos += *used;
    commands.push_back(std::move(c));
  }
  const uint64_t end = first + commands.size();
  if (!malformed && end <= recv_next_) {
    diag_.stats.duplicates += 1;  // our ACK was lost: say again what we have
    ack_due_ = true;
    return;
  }
  AcceptCommands(commands, first, now);
  // The malformed command is the next one expected: refuse it by its index. The ACK above says
  // where the machine stands, so the host neither waits for nor resends the good ones.
  if (malformed && recv_next_ == end && !fault_) {
    RaiseFaultAt(FaultCode::kInvalidCommand, end,
                 "command " + std::to_string(end) + ": " + malformed->message(), now);
  }
}

void MachineSession::AcceptCommands(std::vector<Command>& commands, uint64_t first, TimePoint now) {
  for (size_t k = recv_next_ - first; k < commands.size(); ++k) {
    if (queue_.size() >= cfg_.capacity) {
      // Beyond the credits we gave: a host bug. Keep what fits; the ACK says where we stand.
      diag_.stats.overflow_drops += commands.size() - k;
      if (!fault_) {
        RaiseFaultAt(FaultCode::kProtocolViolation, recv_next_,
                     "the host sent command " + std::to_string(recv_next_) + " beyond its credits",
                     now);
      }
      break;
    }
    queue_.push_back(std::move(commands[k]));
    ++recv_next_;
  }
  DrainKept();
  ack_due_ = true;
}

void MachineSession::KeepBeyondGap(std::span<const uint8_t> payload, uint64_t first) {
  // A frame with a malformed command is not kept: it is refused when it comes in order.
  Result<std::vector<Command>> commands = DecodeCommands(payload);
  if (!commands) return;
  const uint64_t slots_end = exec_next_ + cfg_.capacity;
  for (size_t k = 0; k < commands->size() && first + k < slots_end; ++k) {
    kept_.try_emplace(first + k, std::move((*commands)[k]));
  }
}

void MachineSession::DrainKept() {
  while (!kept_.empty() && kept_.begin()->first <= recv_next_) {
    if (kept_.begin()->first == recv_next_) {
      queue_.push_back(std::move(kept_.begin()->second));
      ++recv_next_;
    }
    kept_.erase(kept_.begin());
  }
}

void MachineSession::HandleGap(TimePoint now) {
  // One NAK per loss, repeated only if the retransmission does not come.
  // Within the interval an ACK still reports what is held beyond the gap.
  if (nak_index_ == recv_next_ && now - last_nak_ < cfg_.nak_interval) {
    ack_due_ = true;
    return;
  }
  nak_index_ = recv_next_;
  last_nak_ = now;
  nak_due_ = true;
}

void MachineSession::HandleUrgent(const FrameView& f) {
  UrgentRequest req;
  if (!DecodePayload(f.payload, req)) {
    diag_.stats.unknown_frames += 1;
    return;
  }
  diag_.stats.urgent_rx += 1;
  if (f.seq == urgent_expected_) {
    ApplyUrgent(req);
    last_urgent_ack_ = MakeUrgentAck(req.op);
    last_urgent_seq_ = f.seq;
    ++urgent_expected_;
    urgent_ack_due_ = true;
  } else if (last_urgent_ack_ && f.seq == last_urgent_seq_) {
    urgent_ack_due_ = true;  // our URGENT_ACK was lost; the operation is not done twice
  }
}

void MachineSession::ApplyUrgent(const UrgentRequest& req) {
  retired_from_ = exec_next_;
  switch (req.op) {
    case UrgentOp::kPause:
      paused_ = true;
      break;
    case UrgentOp::kResume:
      paused_ = false;
      ClearFault();
      break;
    case UrgentOp::kAbort:
      RetireQueue(req.next_index);
      paused_ = false;
      ClearFault();
      break;
    case UrgentOp::kStatus:
      break;
  }
  events_.push_back({MachineEvent::Kind::kUrgent, req.op, exec_next_, {}});
}

void MachineSession::RetireQueue(uint64_t host_next) {
  // Discarded commands count as done without executing; their indices are never used again,
  // so a late DATA frame from before the abort is a duplicate.
  queue_.clear();
  kept_.clear();
  exec_next_ = recv_next_ = std::max(recv_next_, host_next);
  reported_limit_ = exec_next_ + cfg_.capacity;  // the URGENT_ACK reports every slot free
  credit_deadline_ = kNever;
  nak_index_ = UINT64_MAX;
}

UrgentAck MachineSession::MakeUrgentAck(UrgentOp op) const {
  UrgentAck a;
  a.op = op;
  a.state = state();
  a.fault = fault_ ? fault_->code : FaultCode::kNone;
  a.exec_next = exec_next_;
  a.recv_next = recv_next_;
  a.free = free_slots();
  a.liquefier_decidegrees = liquefier_;
  a.chamber_decidegrees = chamber_;
  a.retired_from = retired_from_;
  return a;
}

void MachineSession::PopExecuted(TimePoint now) {
  queue_.pop_front();
  ++exec_next_;
  const uint64_t unreported = exec_next_ + cfg_.capacity - reported_limit_;
  // Report freed slots in batches (fewer, fuller frames from the host); below half full the
  // host should refill soon, so a short timer bounds the wait; near empty, report at once.
  if (unreported >= credit_batch_ || queue_.size() <= credit_batch_) {
    ack_due_ = true;
  } else if (queue_.size() <= cfg_.capacity / 2u && credit_deadline_ == kNever) {
    credit_deadline_ = now + cfg_.credit_delay;
  }
}

void MachineSession::RaiseFault(FaultCode code, std::string message, TimePoint now) {
  RaiseFaultAt(code, exec_next_, std::move(message), now);
}

void MachineSession::RaiseFaultAt(FaultCode code, uint64_t index, std::string message,
                                  TimePoint now) {
  fault_ = FaultReport{code, index, std::move(message)};
  ++fault_seq_;
  fault_due_ = true;
  fault_repeat_at_ = now + cfg_.fault_repeat;
}

void MachineSession::ClearFault() {
  fault_.reset();
  fault_due_ = false;
  fault_repeat_at_ = kNever;
}

void MachineSession::SetTemperatures(int16_t liquefier_decidegrees, int16_t chamber_decidegrees) {
  liquefier_ = liquefier_decidegrees;
  chamber_ = chamber_decidegrees;
}

MachineState MachineSession::state() const {
  if (fault_) return MachineState::kFault;
  if (paused_) return MachineState::kPaused;
  return queue_.empty() ? MachineState::kIdle : MachineState::kRunning;
}

void MachineSession::OnTimer(TimePoint now) {
  if (now >= credit_deadline_) ack_due_ = true;
  if (now >= fault_repeat_at_) {
    // A lost FAULT is not left to the next PING: the report goes again on its own.
    fault_due_ = true;
    fault_repeat_at_ = now + cfg_.fault_repeat;
  }
  if (link_alive_ && now - last_rx_ >= cfg_.link_timeout) {
    link_alive_ = false;
    diag_.stats.link_losses += 1;
    events_.push_back({MachineEvent::Kind::kLinkLost, UrgentOp::kStatus, exec_next_, {}});
  }
}

TimePoint MachineSession::NextDeadline() const {
  TimePoint t = ack_due_ ? kNever : credit_deadline_;
  if (!fault_due_) t = std::min(t, fault_repeat_at_);
  if (link_alive_) t = std::min(t, last_rx_ + cfg_.link_timeout);
  return t;
}

void MachineSession::TakeOutbox(TimePoint now, std::vector<uint8_t>& out) {
  if (!transport_up_) return;
  if (hello_reply_due_) {
    HelloReply r{cfg_.major,       cfg_.minor,       *hello_reply_due_, host_nonce_,
                 cfg_.capacity,    cfg_.max_payload, kUnitsMicrometres, cfg_.resolution_nm,
                 exec_next_,       recv_next_,       state(),           cfg_.machine_id,
                 urgent_expected_, std::nullopt};
    if (cfg_.minor >= 2) r.reports_end = reports_end();
    Send(now, out, FrameType::kHelloReply, 0, EncodePayload(r));
    reported_limit_ = exec_next_ + cfg_.capacity;
    credit_deadline_ = kNever;
    hello_reply_due_.reset();
  }
  if (!linked_) return;
  if (urgent_ack_due_ && last_urgent_ack_) {
    Send(now, out, FrameType::kUrgentAck, last_urgent_seq_, EncodePayload(*last_urgent_ack_));
    urgent_ack_due_ = false;
  }
  if (fault_due_ && fault_) {
    Send(now, out, FrameType::kFault, fault_seq_, EncodePayload(*fault_));
    fault_due_ = false;
    fault_repeat_at_ = now + cfg_.fault_repeat;
  }
  if (nak_due_) {
    AppendCredit(now, out, FrameType::kNak, WireIndex(recv_next_));
    diag_.stats.naks_tx += 1;
  } else if (ack_due_) {
    AppendCredit(now, out, FrameType::kAck, WireIndex(recv_next_));
  }
  if (pong_due_) {
    std::optional<PongStatus> status;
    if (cfg_.minor >= 2) status = PongStatus{plate_, reports_begin_, reports_end()};
    Send(now, out, FrameType::kPong, *pong_due_, EncodePongPayload(MakeCreditReport(), status));
    reported_limit_ = exec_next_ + cfg_.capacity;
    credit_deadline_ = kNever;
    pong_due_.reset();
    // The reports the PING asked for, in number order, after the PONG that numbers them.
    if (reports_due_from_) {
      // One burst in flight: a host still reading the last one (its place moved, but not past
      // the burst: a slow line) is sent nothing more; one whose place stood still since its
      // last PING lost a report, and is sent again from there.
      const uint32_t asked = *reports_due_from_;
      const bool caught_up = asked >= reports_sent_end_;
      const bool stuck = last_report_ask_ == asked;
      if (caught_up || stuck) {
        const uint32_t end = reports_end();
        uint32_t n = std::max(asked, reports_begin_);
        for (uint16_t sent = 0; n < end && sent < cfg_.reports_per_pong; ++n, ++sent) {
          const MachineReport& r = reports_[n - reports_begin_];
          Send(now, out, FrameType::kReport, static_cast<uint16_t>(r.number), EncodePayload(r));
        }
        reports_sent_end_ = std::max(reports_sent_end_, n);
      }
      last_report_ask_ = asked;
      reports_due_from_.reset();
    }
  }
}

uint32_t MachineSession::AddMeasuredRoad(const MeasuredRoad& road) {
  MachineReport r;
  r.number = reports_end();
  r.kind = static_cast<uint8_t>(ReportKind::kRoadMeasured);
  r.road = road;
  reports_.push_back(r);
  while (reports_.size() > std::max<uint32_t>(cfg_.report_capacity, 1)) {
    reports_.pop_front();
    ++reports_begin_;
  }
  return r.number;
}

CreditReport MachineSession::MakeCreditReport() const {
  CreditReport r{WireIndex(recv_next_), WireIndex(exec_next_), free_slots(), state(), {}};
  // The runs of kept commands, lowest first.
  for (auto it = kept_.begin(); it != kept_.end() && r.sack.size() < kMaxSackRanges;) {
    uint64_t end = it->first + 1;
    const uint64_t begin = it->first;
    for (++it; it != kept_.end() && it->first == end; ++it) ++end;
    r.sack.push_back({WireIndex(begin), WireIndex(end)});
  }
  return r;
}

void MachineSession::AppendCredit(TimePoint now, std::vector<uint8_t>& out, FrameType type,
                                  uint16_t seq) {
  Send(now, out, type, seq, EncodeAckPayload(MakeCreditReport()));
  reported_limit_ = exec_next_ + cfg_.capacity;
  credit_deadline_ = kNever;
  ack_due_ = nak_due_ = false;
  diag_.stats.credits = free_slots();
}

void MachineSession::Send(TimePoint now, std::vector<uint8_t>& out, FrameType type, uint16_t seq,
                          std::span<const uint8_t> payload) {
  diag_.SendFrame(now, out, type, seq, payload);
}

std::vector<MachineEvent> MachineSession::TakeEvents() { return std::exchange(events_, {}); }

LinkStats MachineSession::stats() const {
  return WithDecoderCounters(diag_.stats, decoder_.counters());
}

std::string MachineSession::DumpDiagnostics(TimePoint now) const {
  return diag_.Dump(now, decoder_.counters(),
                    fmt::format("machine link: {}, executed < {}, received < {}",
                                MachineStateName(state()), exec_next_, recv_next_));
}

Status MachineSession::CheckInvariants() const {
  auto bad = [](const char* what) { return Status::Internal(std::string("machine: ") + what); };
  if (exec_next_ > recv_next_) return bad("exec_next > recv_next");
  if (recv_next_ - exec_next_ > cfg_.capacity) return bad("queue beyond capacity");
  if (queue_.size() != recv_next_ - exec_next_) return bad("queue size != recv - exec");
  if (reported_limit_ > exec_next_ + cfg_.capacity) return bad("credit given for no slot");
  if (credit_deadline_ != kNever && reported_limit_ == exec_next_ + cfg_.capacity) {
    return bad("credit timer armed with nothing to report");
  }
  if (fault_ && state() != MachineState::kFault) return bad("fault not reported as state");
  if (fault_.has_value() != (fault_repeat_at_ != kNever)) {
    return bad("fault report repeat armed exactly while a fault is active");
  }
  if (reports_.size() > std::max<uint32_t>(cfg_.report_capacity, 1)) {
    return bad("more reports held than report_capacity");
  }
  if (!kept_.empty() &&
      (kept_.begin()->first <= recv_next_ || kept_.rbegin()->first >= exec_next_ + cfg_.capacity)) {
    return bad("a kept command outside (recv_next, exec_next + capacity)");
  }
  return Status::Ok();
}

}  // namespace fdm::hwlink
