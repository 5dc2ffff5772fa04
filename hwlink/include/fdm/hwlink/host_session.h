// HostSession: the host's side of the machine link as a state machine with no I/O. It numbers
// submitted commands with 64-bit absolute indices, frames them into DATA frames within the
// machine's credits and the in-flight window, sized for the loss rate it observes (LossEstimate),
// retransmits on timeout (RTT-based, RFC 6298 rules, bounded and backed off) or as soon as a
// report shows a later transmission arrived, keeps a heartbeat, sends urgent operations ahead
// of everything, and on every (re)connection resumes from what the machine reports it holds, so
// that nothing is executed twice and nothing is skipped.
//
// Guarantees: the host never sends a command at or beyond the machine's credit limit; commands
// reach the machine in index order, each accepted once (the machine drops what it already has);
// a command is kept until the machine reports it executed.
//
// Thread-safety: none. Drive it from one thread (SerialTransport's I/O thread).
#pragma once

#include <chrono>
#include <cstdint>
#include <deque>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "fdm/common/result.h"
#include "fdm/hwlink/commands.h"
#include "fdm/hwlink/diagnostics.h"
#include "fdm/hwlink/endpoint.h"
#include "fdm/hwlink/frame_codec.h"
#include "fdm/hwlink/loss_estimate.h"
#include "fdm/hwlink/messages.h"

namespace fdm::hwlink {

struct HostConfig {
  uint64_t start_index = 0;  // index of the first command submitted
  // False: a new program, numbered from max(start_index, the machine's recv_next) (a machine
  // whose indices are above start_index once commands are numbered fails the handshake).
  // True: a host restarted from a checkpoint at start_index of the program the machine holds;
  // commands below the machine's indices count as received or executed.
  bool resume_checkpoint = false;
  uint32_t nonce = 1;  // tells this host's handshakes from older ones
  uint8_t major = kProtocolMajor;
  uint8_t minor = kProtocolMinor;
  // PING period while connected.
  Duration heartbeat_interval = std::chrono::milliseconds(250);
  // Silence after which the link is lost.
  Duration link_timeout = std::chrono::seconds(3);
  // Retransmission timeout before any RTT sample, and its bounds.
  Duration rto_initial = std::chrono::milliseconds(200);
  Duration rto_min = std::chrono::milliseconds(25);
  Duration rto_max = std::chrono::seconds(5);
  // HELLO retry interval, doubling up to hello_max.
  Duration hello_min = std::chrono::milliseconds(100);
  Duration hello_max = std::chrono::seconds(2);
  uint16_t max_frames_in_flight = 32;
  uint8_t max_payload = kMaxPayload;  // DATA payload limit on a clean line
  uint8_t min_payload = 16;           // floor of the adaptive limit on a noisy line
};

enum class HostState : uint8_t {
  kHandshaking,  // sending HELLO until the machine answers
  kConnected,    // streaming
  kRefused,      // the machine speaks another major version (terminal)
  kFailed,       // the machine's state cannot be reconciled with this host's (terminal)
};
std::string_view HostStateName(HostState s);

// What happened, for the daemon. Taken with TakeEvents().
struct HostEvent {
  enum class Kind : uint8_t {
    kConnected,    // handshake done; exec_next/recv_next are the machine's
    kRefused,      // message names both versions
    kFailed,       // message says why the session cannot go on
    kProgress,     // exec_next advanced
    kLinkLost,     // silence longer than the link timeout, or the device vanished
    kFault,        // the machine reported a fault
    kUrgentDone,   // an urgent operation was acknowledged (urgent has the status)
    kAborted,      // abort done: every command submitted from exec_next on was discarded,
                   // unexecuted; the indices below recv_next are retired and the next command
                   // submitted takes recv_next (unsent indices are given out again)
    kPlate,        // a 1.2 machine's plate sensor changed (plate), or reported for the first time
    kReport,       // the next report of a 1.2 machine arrived (report), in number order
    kReportsLost,  // the machine dropped reports before this host read them (message says which)
  };
  Kind kind;
  uint64_t exec_next = 0;
  uint64_t recv_next = 0;
  std::string message;
  FaultReport fault;
  UrgentAck urgent;
  PlateState plate = PlateState::kUnknown;
  MachineReport report;
};

class HostSession final : public LinkEndpoint {
 public:
  explicit HostSession(const HostConfig& config = {});

  // Queues a command; returns its absolute index. InvalidArgument/OutOfRange when it cannot be
  // encoded, FailedPrecondition after a refusal or failure or while an abort is in progress.
  Result<uint64_t> Submit(const Command& command);
  // Queues an urgent operation (sent before any DATA, outside the credits). An abort also stops
  // DATA until the machine confirms it.
  Status SendUrgent(UrgentOp op);

  void OnBytes(std::span<const uint8_t> bytes, TimePoint now) override;
  void OnTimer(TimePoint now) override;
  void TakeOutbox(TimePoint now, std::vector<uint8_t>& out) override;
  TimePoint NextDeadline() const override;
  void OnTransportUp(TimePoint now) override;
  void OnTransportDown(TimePoint now) override;
  std::string DumpDiagnostics(TimePoint now) const override;

  // Events since the last call, oldest first.
  std::vector<HostEvent> TakeEvents();

  HostState state() const { return state_; }
  uint64_t exec_next() const { return exec_known_; }  // all below were executed
  uint64_t acked() const { return acked_; }           // all below were received
  uint64_t sent_next() const { return sent_next_; }
  uint64_t next_index() const { return next_index_; }  // index the next Submit gets
  uint64_t credit_limit() const { return credit_limit_; }
  size_t frames_in_flight() const { return frames_.size(); }
  size_t payload_limit() const { return cur_payload_; }
  const HelloReply& machine() const { return machine_; }
  LinkStats stats() const;

  // ---- Reports of a 1.2 machine. The host reads them in number order from the machine's next
  // number at the first handshake on, across link losses; each arrives once as a kReport event.
  PlateState plate() const { return plate_; }
  // The next report this host waits for (none before a 1.2 handshake).
  std::optional<uint32_t> report_next() const { return report_next_; }
  // From the latest PONG with a status: the machine's next report number, and the commands it
  // had executed by then (every report of a command below it is numbered below reports_end).
  uint32_t reports_end() const { return reports_end_; }
  uint64_t reports_end_exec() const { return reports_end_exec_; }
  // True when every report the machine made for commands below `index` has arrived.
  bool ReportsInBelow(uint64_t index) const {
    return report_next_ && reports_end_exec_ >= index && *report_next_ >= reports_end_;
  }

  // Checks the invariants listed below; Internal naming the broken one.
  Status CheckInvariants() const;

 private:
  // A DATA frame sent and not yet fully acknowledged.
  struct InFlight {
    uint64_t first;  // index of its first command
    uint64_t end;    // one past its last command
    size_t wire_bytes;
    TimePoint sent;
    uint64_t xmit;        // the order of its latest transmission among everything sent
    bool retransmission;  // held commands sent before (no RTT sample: Karn's rule)
    bool sacked = false;  // the machine reported holding all of it (selective acknowledgement)
    bool resend = false;  // to be sent again, alone, before any new frame
    bool selectively_resent = false;
    bool counted = false;  // the latest transmission's fate is in loss_
    // Sent again on a guess (a timeout, a NAK naming no run): which copy arrived is unknown.
    bool guessed = false;
  };

  void EnterHandshake(TimePoint now);
  void HandleFrame(const FrameView& f, TimePoint now);
  void HandleHelloReply(const FrameView& f, TimePoint now);
  void ApplyHandshake(const HelloReply& reply, TimePoint now);
  void HandleCredit(const CreditReport& report, TimePoint now, bool nak);
  void AdvanceAck(uint64_t recv, TimePoint now);
  void AdvanceExec(uint64_t exec);
  void HandleUrgentAck(const FrameView& f);
  void FinishAbort(const UrgentAck& ack);
  void ResumeUrgent(uint16_t machine_next);
  void HandleFault(const FrameView& f);
  // The first handshake of a new program: renumbers an empty program from the machine's
  // recv_next; false (and the session failed) when commands are numbered below it.
  bool NumberNewProgram(const HelloReply& reply);
  void HandlePong(const FrameView& f, TimePoint now);
  void HandlePongStatus(const PongStatus& status, uint64_t exec);
  void HandleReport(const FrameView& f);
  // Forgets the frames in flight (counted as retransmitted): everything from acked_ on is sent
  // again; the retransmission and probe timers stop.
  void DropInFlight();
  void Rewind(bool timeout);
  // A loss the machine's report or a probe proved. With selective acknowledgement (a 1.1
  // machine) only the frames it does not hold are sent again; otherwise go back N.
  void OnLoss(uint64_t below, TimePoint sent_before);
  void MarkSacked(const CreditReport& report, uint64_t recv);
  // The frame arrived (acknowledged or reported held): counted as delivered, and if it was sent
  // only since any guess, everything sent before it that has not arrived is lost.
  void Delivered(InFlight& fr);
  // Marks lost, for resending, every frame not held whose latest transmission went out before
  // one known to have arrived (the line is FIFO). True if one was.
  bool ResendOvertaken();
  void CountLost(InFlight& fr);
  // The payload limit for the loss rate observed, in [min_payload, payload_cap_].
  void UpdatePayloadLimit();
  // One past the last command of a frame from `first` (below `limit`): as many as fit in the
  // payload limit, one more if that carries more payload per byte sent, at least one.
  uint64_t FrameEnd(uint64_t first, uint64_t limit) const;
  void AppendResends(TimePoint now, std::vector<uint8_t>& out);
  // Appends a DATA frame of the commands [first, end); returns its wire size.
  size_t SendCommands(TimePoint now, std::vector<uint8_t>& out, uint64_t first, uint64_t end);
  void SampleRtt(Duration rtt);
  void ArmProbe(TimePoint now);
  void Refuse(std::string message);
  void Fail(std::string message);
  void AppendHello(TimePoint now, std::vector<uint8_t>& out);
  void AppendPing(TimePoint now, std::vector<uint8_t>& out);
  void AppendUrgent(TimePoint now, std::vector<uint8_t>& out);
  void AppendData(TimePoint now, std::vector<uint8_t>& out);
  void Send(TimePoint now, std::vector<uint8_t>& out, FrameType type, uint16_t seq,
            std::span<const uint8_t> payload);
  void Emit(HostEvent::Kind kind, std::string message = {});

  // ---- Constant after construction.
  HostConfig cfg_;

  // ---- Link state.
  HostState state_ = HostState::kHandshaking;
  bool transport_up_ = true;
  FrameDecoder decoder_;
  Diagnostics diag_;
  HelloReply machine_;
  bool ever_connected_ = false;

  // ---- The program. Invariants:
  //   store_ holds the commands [store_begin_, next_index_), encoded;
  //   start_index_ <= store_begin_ <= next_index_;
  //   store_begin_ <= max(exec_known_, start_index_), and nothing below
  //     min(exec_known_, next_index_) is kept (executed commands are dropped);
  //   exec_known_ <= acked_ <= sent_next_ <= sent_high_;
  //   connected: sent_next_ <= credit_limit_.
  uint64_t start_index_;
  uint64_t store_begin_;
  uint64_t next_index_;
  std::deque<std::vector<uint8_t>> store_;
  uint64_t exec_known_;
  uint64_t acked_;
  uint64_t sent_next_;
  uint64_t sent_high_;     // highest index sent since the handshake (for Karn's rule)
  uint64_t sent_max_;      // one past the highest index ever sent (an abort retires below it)
  uint64_t credit_limit_;  // the machine can hold every command below this index

  // ---- Frames in flight. Invariants: contiguous, frames_.front().first <= acked_ <
  //   frames_.front().end, frames_.back().end == sent_next_ (empty: sent_next_ == acked_);
  //   inflight_bytes_ is the sum of their sizes; at most max_frames_in_flight;
  //   rtx_deadline_ is kNever exactly when none is in flight; the first frame is never sacked
  //   (it holds acked_, which the machine does not have).
  std::deque<InFlight> frames_;
  size_t inflight_bytes_ = 0;
  TimePoint rtx_deadline_ = kNever;
  size_t cur_payload_;  // adaptive DATA payload limit, in [min_payload, payload_cap_]
  size_t payload_cap_;  // min(max_payload, the machine's max_payload), at least min_payload
  uint64_t last_nak_index_ = UINT64_MAX;
  TimePoint last_nak_time_{};
  LossEstimate loss_;
  uint64_t xmit_count_ = 0;      // DATA and PING transmissions so far
  uint64_t delivered_xmit_ = 0;  // the latest of them known to have arrived

  // ---- Retransmission timing (RFC 6298). Invariant: rto_min <= rto_ <= rto_max.
  Duration srtt_{0}, rttvar_{0}, rto_;
  bool have_rtt_ = false;

  // ---- Handshake and heartbeat.
  bool hello_due_ = true;
  TimePoint next_hello_{};
  Duration hello_backoff_;
  TimePoint last_rx_{};
  TimePoint next_ping_ = kNever;
  uint16_t ping_token_ = 0;
  bool ping_outstanding_ = false;
  bool ping_due_ = false;
  TimePoint ping_sent_{};
  // Tail-loss probe: when acknowledgements are late, a PING goes out early. The line is FIFO, so
  // a PONG that reports less received than was sent before its PING proves a loss.
  TimePoint probe_deadline_ = kNever;
  uint64_t ping_mark_ = 0;  // sent_next_ when the outstanding PING was sent (0: none)
  uint64_t ping_xmit_ = 0;  // its transmission order

  // ---- Urgent lane. Invariants: urgent_inflight_ implies !urgent_queue_.empty();
  //   abort_pending_ exactly when an abort is queued.
  std::deque<UrgentOp> urgent_queue_;
  uint16_t urgent_seq_ = 0;
  bool urgent_inflight_ = false;
  bool urgent_sent_ = false;  // the front operation went out under urgent_seq_
  bool urgent_due_ = false;
  TimePoint urgent_deadline_ = kNever;
  bool abort_pending_ = false;
  // The machine refused this command as malformed (FAULT 5): no DATA from it on until a RESUME
  // or ABORT is acknowledged (UINT64_MAX: none).
  uint64_t hold_from_ = UINT64_MAX;

  // ---- Reports.
  bool have_fault_seq_ = false;
  uint16_t last_fault_seq_ = 0;
  uint64_t progress_reported_;
  std::vector<HostEvent> events_;

  // ---- Machine reports (1.2). Invariant: report_next_ is set once a 1.2 machine connected.
  std::optional<uint32_t> report_next_;
  PlateState plate_ = PlateState::kUnknown;
  bool plate_reported_ = false;
  uint32_t reports_end_ = 0;
  uint64_t reports_end_exec_ = 0;
};

}  // namespace fdm::hwlink
