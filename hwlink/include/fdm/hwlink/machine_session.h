// MachineSession: the machine's side of the link as a state machine with no I/O. It answers
// the handshake with the machine's identity, buffer and indices, accepts DATA frames strictly
// in index order into a bounded command queue (dropping duplicates, NAKing gaps), reports
// credits as the executor frees slots, answers heartbeats, carries out urgent operations at
// once, and reports faults. The FDM simulator is a machine built on top of it.
//
// Guarantees: every command index is queued at most once and executed in order; the queue never
// holds more than `capacity` commands; after a link loss the queue and the indices are kept, so
// a reconnecting host resumes exactly where the machine stands.
//
// Thread-safety: none. Drive it from one thread.
#pragma once

#include <chrono>
#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "fdm/hwlink/commands.h"
#include "fdm/hwlink/diagnostics.h"
#include "fdm/hwlink/endpoint.h"
#include "fdm/hwlink/frame_codec.h"
#include "fdm/hwlink/messages.h"

namespace fdm::hwlink {

struct MachineConfig {
  std::string machine_id = "FDM1600";
  uint16_t capacity = 64;  // command slots; at most 16384
  uint8_t max_payload = kMaxPayload;
  uint32_t resolution_nm = 1000;
  uint8_t major = kProtocolMajor;
  uint8_t minor = kProtocolMinor;
  // Host silence after which a link loss is reported.
  Duration link_timeout = std::chrono::seconds(3);
  // Below half full, the longest a freed slot waits to be reported.
  Duration credit_delay = std::chrono::milliseconds(2);
  uint16_t credit_batch = 0;  // report at once when this many slots freed (0: capacity / 4)
  // A NAK for the same gap is repeated no sooner.
  Duration nak_interval = std::chrono::milliseconds(2);
  uint64_t first_index = 0;  // exec_next and recv_next at power-up
  // An active fault is reported again this long after its last report, PINGs or not.
  Duration fault_repeat = std::chrono::milliseconds(500);
  // 1.2: reports kept for the host to read (the oldest are dropped beyond this), and how many
  // go out after one PONG.
  uint32_t report_capacity = 4096;
  uint16_t reports_per_pong = 32;
};

// What happened, for the machine's controller.
struct MachineEvent {
  enum class Kind : uint8_t {
    kConnected,  // a host completed the handshake
    kRefused,    // a host of another major version was refused (message names both)
    kLinkLost,   // no frame from the host for the link timeout
    kUrgent,     // an urgent operation was carried out (op)
    kRebased,    // idle and a new program starts later: the indices jumped to `index`
  };
  Kind kind;
  UrgentOp op = UrgentOp::kStatus;
  uint64_t index = 0;
  std::string message;
};

class MachineSession final : public LinkEndpoint {
 public:
  explicit MachineSession(const MachineConfig& config = {});

  void OnBytes(std::span<const uint8_t> bytes, TimePoint now) override;
  void OnTimer(TimePoint now) override;
  void TakeOutbox(TimePoint now, std::vector<uint8_t>& out) override;
  TimePoint NextDeadline() const override;
  void OnTransportUp(TimePoint now) override;
  void OnTransportDown(TimePoint now) override;
  std::string DumpDiagnostics(TimePoint now) const override;

  // ---- The executor's side.
  // True when a command is queued and the machine is neither paused nor in fault.
  bool CanExecute() const { return !queue_.empty() && !paused_ && !fault_; }
  // The oldest queued command; its index is exec_next(). REQUIRES: queued() > 0.
  const Command& Front() const { return queue_.front(); }
  // The front command has been executed: frees its slot (reported as a credit).
  // REQUIRES: queued() > 0.
  void PopExecuted(TimePoint now);
  // Stops execution and reports `code` at the executing command, exec_next(), at once; the
  // report is repeated with every PONG and `fault_repeat` after the last one from `now` on,
  // until resumed or aborted.
  void RaiseFault(FaultCode code, std::string message, TimePoint now);
  // Temperatures reported in URGENT_ACK.
  void SetTemperatures(int16_t liquefier_decidegrees, int16_t chamber_decidegrees);
  // 1.2: the plate sensor's state, reported in every PONG.
  void SetPlate(PlateState plate) { plate_ = plate; }
  // 1.2: keeps a measurement of the road just laid for the host to read; returns its report
  // number. Make it before popping the ROAD, so a host that sees the command executed knows its
  // report is numbered. The oldest report is dropped beyond `report_capacity`.
  uint32_t AddMeasuredRoad(const MeasuredRoad& road);

  std::vector<MachineEvent> TakeEvents();

  MachineState state() const;
  bool linked() const { return linked_; }
  bool paused() const { return paused_; }
  uint64_t exec_next() const { return exec_next_; }
  uint64_t recv_next() const { return recv_next_; }
  PlateState plate() const { return plate_; }
  uint32_t reports_end() const { return reports_begin_ + static_cast<uint32_t>(reports_.size()); }
  size_t queued() const { return queue_.size(); }
  uint16_t free_slots() const { return static_cast<uint16_t>(cfg_.capacity - queue_.size()); }
  const MachineConfig& config() const { return cfg_; }
  LinkStats stats() const;

  // Checks the invariants listed below; Internal naming the broken one.
  Status CheckInvariants() const;

 private:
  void HandleFrame(const FrameView& f, TimePoint now);
  void HandleHello(const FrameView& f);
  void HandleData(const FrameView& f, TimePoint now);
  void AcceptCommands(std::vector<Command>& commands, uint64_t first, TimePoint now);
  void HandleGap(TimePoint now);
  // Keeps the commands of a frame that arrived beyond a gap, within the buffer's slots.
  void KeepBeyondGap(std::span<const uint8_t> payload, uint64_t first);
  // Moves kept commands that are now next in line into the queue.
  void DrainKept();
  // RaiseFault naming `index`: the refused command for faults 5 and 6.
  void RaiseFaultAt(FaultCode code, uint64_t index, std::string message, TimePoint now);
  void ClearFault();
  void HandleUrgent(const FrameView& f);
  void ApplyUrgent(const UrgentRequest& req);
  void RetireQueue(uint64_t host_next);
  UrgentAck MakeUrgentAck(UrgentOp op) const;
  CreditReport MakeCreditReport() const;
  void AppendCredit(TimePoint now, std::vector<uint8_t>& out, FrameType type, uint16_t seq);
  void Send(TimePoint now, std::vector<uint8_t>& out, FrameType type, uint16_t seq,
            std::span<const uint8_t> payload);

  // ---- Constant after construction.
  MachineConfig cfg_;
  uint16_t credit_batch_;

  // ---- Link state.
  FrameDecoder decoder_;
  Diagnostics diag_;
  bool transport_up_ = true;
  bool linked_ = false;      // a host completed a handshake (kept across link losses)
  bool link_alive_ = false;  // a frame arrived within the link timeout
  TimePoint last_rx_{};
  uint32_t host_nonce_ = 0;

  // ---- The queue. Invariants: exec_next_ <= recv_next_ <= exec_next_ + capacity;
  //   queue_ holds exactly the commands [exec_next_, recv_next_);
  //   reported_limit_ <= exec_next_ + capacity (a credit given is a slot that exists);
  //   credit_deadline_ is armed only while freed slots are unreported.
  uint64_t exec_next_;
  uint64_t recv_next_;
  std::deque<Command> queue_;
  uint64_t reported_limit_;
  TimePoint credit_deadline_ = kNever;
  uint64_t nak_index_ = UINT64_MAX;  // recv_next_ when the last NAK was sent
  // Commands that arrived beyond a gap (selective acknowledgement). Invariant: every key is in
  // (recv_next_, exec_next_ + capacity), so queue and kept commands fit the slots together.
  std::map<uint64_t, Command> kept_;
  TimePoint last_nak_{};

  // ---- Execution state.
  bool paused_ = false;
  std::optional<FaultReport> fault_;
  uint16_t fault_seq_ = 0;
  TimePoint fault_repeat_at_ = kNever;  // the next report of fault_ (kNever: none active)
  int16_t liquefier_ = 0, chamber_ = 0;

  // ---- Pending output.
  std::optional<bool> hello_reply_due_;  // the `accepted` flag of the reply to send
  bool ack_due_ = false;
  bool nak_due_ = false;
  std::optional<uint16_t> pong_due_;
  bool fault_due_ = false;
  bool urgent_ack_due_ = false;
  uint16_t urgent_expected_ = 0;              // kept across handshakes (reported in HELLO_REPLY)
  uint64_t retired_from_ = 0;                 // exec_next_ before the last urgent operation
  std::optional<UrgentAck> last_urgent_ack_;  // for a duplicate URGENT
  uint16_t last_urgent_seq_ = 0;

  std::vector<MachineEvent> events_;

  // ---- Reports (1.2). Invariant: reports_ holds the numbers [reports_begin_, reports_end()),
  //   at most report_capacity of them.
  PlateState plate_ = PlateState::kUnknown;
  uint32_t reports_begin_ = 0;
  std::deque<MachineReport> reports_;
  std::optional<uint32_t> reports_due_from_;  // the reports a PING asked for, sent after the PONG
  uint32_t reports_sent_end_ = 0;             // one past the last report sent since the handshake
  std::optional<uint32_t> last_report_ask_;   // the place the previous PING asked from
};

}  // namespace fdm::hwlink
