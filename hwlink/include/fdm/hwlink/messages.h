// The payloads of the link's control frames (everything but DATA), as value types with their
// encodings. docs/PROTOCOL.md gives each layout. Pure functions; thread-safe.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "fdm/hwlink/wire.h"

namespace fdm::hwlink {

// HELLO (host to machine). `base` is the lowest command index the host can still send.
struct Hello {
  uint8_t major = kProtocolMajor;
  uint8_t minor = kProtocolMinor;
  uint32_t nonce = 0;
  uint64_t base = 0;
  bool new_program = false;  // this host's first handshake: an idle machine may adopt `base`
  friend bool operator==(const Hello&, const Hello&) = default;
};

// HELLO_REPLY (machine to host): who the machine is and where its program stands.
struct HelloReply {
  uint8_t major = kProtocolMajor;
  uint8_t minor = kProtocolMinor;
  bool accepted = true;     // false: the machine refuses the host's major version
  uint32_t nonce = 0;       // the HELLO's nonce, echoed
  uint16_t capacity = 0;    // command slots in the machine's buffer
  uint8_t max_payload = 0;  // the longest DATA payload the machine takes
  uint8_t units = kUnitsMicrometres;
  uint32_t resolution_nm = 1000;  // the machine's positioning step
  uint64_t exec_next = 0;         // every command below this index has been executed
  uint64_t recv_next = 0;         // every command below this index has been received
  MachineState state = MachineState::kIdle;
  std::string machine_id;    // at most 64 bytes
  uint16_t urgent_next = 0;  // the urgent sequence the machine carries out next
  // 1.2: the number the machine's next report will take (a host reads reports from here on).
  std::optional<uint32_t> reports_end;
  friend bool operator==(const HelloReply&, const HelloReply&) = default;
};

// A run of commands the machine holds beyond its received index (selective acknowledgement):
// the low 16 bits of its first index and of one past its last.
struct SackRange {
  uint16_t begin_lo = 0;
  uint16_t end_lo = 0;
  friend bool operator==(const SackRange&, const SackRange&) = default;
};
inline constexpr size_t kMaxSackRanges = 4;

// The credit fields of ACK, NAK and PONG. In ACK and NAK the low bits of the received index
// travel in the frame's SEQ; PONG carries them in its payload because its SEQ is the token.
// Protocol 1.1 appends the selective acknowledgement: a count and that many ranges, lowest
// first (nothing at all when there are none, so 1.0 decoders read the same bytes).
struct CreditReport {
  uint16_t recv_lo = 0;
  uint16_t exec_lo = 0;
  uint16_t free = 0;  // free command slots
  MachineState state = MachineState::kIdle;
  std::vector<SackRange> sack;  // at most kMaxSackRanges
  friend bool operator==(const CreditReport&, const CreditReport&) = default;
};

// What a 1.2 PONG appends after the selective acknowledgement: the plate sensor's state and the
// numbers of the reports the machine holds, [reports_begin, reports_end).
struct PongStatus {
  PlateState plate = PlateState::kUnknown;
  uint32_t reports_begin = 0;  // the oldest report still held (older ones were dropped)
  uint32_t reports_end = 0;    // the number the next report will take
  friend bool operator==(const PongStatus&, const PongStatus&) = default;
};

// PING payload: empty from a 1.0 or 1.1 host; a 1.2 host asks for the reports from
// `report_next` on, which the machine sends after its PONG.
struct PingRequest {
  std::optional<uint32_t> report_next;
  friend bool operator==(const PingRequest&, const PingRequest&) = default;
};

// A road the machine measured after laying it (ReportKind::kRoadMeasured). Lengths in integer
// micrometres, the flow in 0.001 mm^3/s as commanded.
struct MeasuredRoad {
  uint64_t index = 0;  // the ROAD command's absolute index
  uint32_t z_um = 0;   // the top of its layer
  uint16_t thickness_um = 0;
  uint16_t commanded_width_um = 0;
  uint16_t flow_nl_s = 0;  // nanolitres (0.001 mm^3) per second
  uint16_t measured_width_um = 0;
  friend bool operator==(const MeasuredRoad&, const MeasuredRoad&) = default;
};

// REPORT (machine to host, 1.2): report `number` of the machine's life (numbers only grow). A
// kind the decoder does not know keeps its number and kind, and nothing else.
struct MachineReport {
  uint32_t number = 0;
  uint8_t kind = static_cast<uint8_t>(ReportKind::kRoadMeasured);
  MeasuredRoad road;  // kRoadMeasured
  friend bool operator==(const MachineReport&, const MachineReport&) = default;
};

// URGENT (host to machine).
struct UrgentRequest {
  UrgentOp op = UrgentOp::kStatus;
  uint64_t next_index = 0;  // ABORT only: one past the highest index the host ever sent
  friend bool operator==(const UrgentRequest&, const UrgentRequest&) = default;
};

// URGENT_ACK (machine to host): the operation is done; the machine's full status.
struct UrgentAck {
  UrgentOp op = UrgentOp::kStatus;
  MachineState state = MachineState::kIdle;
  FaultCode fault = FaultCode::kNone;
  uint64_t exec_next = 0;
  uint64_t recv_next = 0;
  uint16_t free = 0;
  int16_t liquefier_decidegrees = 0;
  int16_t chamber_decidegrees = 0;
  // ABORT: [retired_from, exec_next) were discarded unexecuted; other ops: exec_next.
  uint64_t retired_from = 0;
  friend bool operator==(const UrgentAck&, const UrgentAck&) = default;
};

// FAULT (machine to host).
struct FaultReport {
  FaultCode code = FaultCode::kNone;
  uint64_t index = 0;   // the command the machine was executing or refused
  std::string message;  // at most 200 bytes of text
  friend bool operator==(const FaultReport&, const FaultReport&) = default;
};

// Encoders: the payload bytes of each message.
std::vector<uint8_t> EncodePayload(const Hello& m);
std::vector<uint8_t> EncodePayload(const HelloReply& m);
std::vector<uint8_t> EncodePayload(const UrgentRequest& m);
std::vector<uint8_t> EncodePayload(const UrgentAck& m);
std::vector<uint8_t> EncodePayload(const FaultReport& m);
// ACK/NAK payload (without recv_lo, which is the SEQ) and PONG payload (with it).
std::vector<uint8_t> EncodeAckPayload(const CreditReport& m);
// A PONG with `status` (1.2) always carries the run count, 0 included, so the status follows it.
std::vector<uint8_t> EncodePongPayload(const CreditReport& m,
                                       const std::optional<PongStatus>& status = std::nullopt);
std::vector<uint8_t> EncodePayload(const PingRequest& m);
std::vector<uint8_t> EncodePayload(const MachineReport& m);

// Decoders: false when the payload is too short or a field is out of range. Extra trailing
// bytes are allowed (a later minor version may append fields), except in FAULT, whose message
// runs to the end of the payload.
bool DecodePayload(std::span<const uint8_t> p, Hello& m);
bool DecodePayload(std::span<const uint8_t> p, HelloReply& m);
bool DecodePayload(std::span<const uint8_t> p, UrgentRequest& m);
bool DecodePayload(std::span<const uint8_t> p, UrgentAck& m);
bool DecodePayload(std::span<const uint8_t> p, FaultReport& m);
bool DecodeAckPayload(std::span<const uint8_t> p, uint16_t seq, CreditReport& m);
// `status` is set when the PONG carries one (1.2), reset otherwise.
bool DecodePongPayload(std::span<const uint8_t> p, CreditReport& m,
                       std::optional<PongStatus>* status = nullptr);
bool DecodePayload(std::span<const uint8_t> p, PingRequest& m);
bool DecodePayload(std::span<const uint8_t> p, MachineReport& m);

// Reads only the version bytes of a HELLO or HELLO_REPLY: they never move, so a refusal can
// name the other side's version even when the rest of its layout is unknown.
bool PeekVersion(std::span<const uint8_t> p, uint8_t& major, uint8_t& minor);

}  // namespace fdm::hwlink
