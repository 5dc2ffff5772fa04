#include "fdm/hwlink/messages.h"

#include <algorithm>
#include <cstring>

#include "fdm/hwlink/byte_order.h"

namespace fdm::hwlink {
namespace {

constexpr size_t kMaxMachineId = 64;
constexpr size_t kMaxFaultMessage = 200;

bool ValidState(uint8_t s) { return s <= static_cast<uint8_t>(MachineState::kFault); }
bool ValidOp(uint8_t op) { return op >= 1 && op <= 4; }
bool ValidFault(uint8_t f) { return f <= static_cast<uint8_t>(FaultCode::kEmergencyStop); }

void PutMagicAndVersion(std::vector<uint8_t>& out, uint8_t major, uint8_t minor) {
  out.insert(out.end(), std::begin(kHelloMagic), std::end(kHelloMagic));
  out.push_back(major);
  out.push_back(minor);
}

}  // namespace

std::vector<uint8_t> EncodePayload(const Hello& m) {
  std::vector<uint8_t> out;
  PutMagicAndVersion(out, m.major, m.minor);
  PutLe(out, m.nonce, 4);
  PutLe(out, m.base, 8);
  out.push_back(m.new_program ? 1 : 0);
  return out;
}

std::vector<uint8_t> EncodePayload(const HelloReply& m) {
  std::vector<uint8_t> out;
  PutMagicAndVersion(out, m.major, m.minor);
  out.push_back(m.accepted ? 1 : 0);
  PutLe(out, m.nonce, 4);
  PutLe(out, m.capacity, 2);
  out.push_back(m.max_payload);
  out.push_back(m.units);
  PutLe(out, m.resolution_nm, 4);
  PutLe(out, m.exec_next, 8);
  PutLe(out, m.recv_next, 8);
  out.push_back(static_cast<uint8_t>(m.state));
  const size_t n = std::min(m.machine_id.size(), kMaxMachineId);
  out.push_back(static_cast<uint8_t>(n));
  out.insert(out.end(), m.machine_id.begin(), m.machine_id.begin() + static_cast<long>(n));
  PutLe(out, m.urgent_next, 2);
  if (m.reports_end) PutLe(out, *m.reports_end, 4);
  return out;
}

std::vector<uint8_t> EncodePayload(const UrgentRequest& m) {
  std::vector<uint8_t> out = {static_cast<uint8_t>(m.op)};
  if (m.op == UrgentOp::kAbort) PutLe(out, m.next_index, 8);
  return out;
}

std::vector<uint8_t> EncodePayload(const UrgentAck& m) {
  std::vector<uint8_t> out;
  out.push_back(static_cast<uint8_t>(m.op));
  out.push_back(static_cast<uint8_t>(m.state));
  out.push_back(static_cast<uint8_t>(m.fault));
  PutLe(out, m.exec_next, 8);
  PutLe(out, m.recv_next, 8);
  PutLe(out, m.free, 2);
  PutLe(out, static_cast<uint16_t>(m.liquefier_decidegrees), 2);
  PutLe(out, static_cast<uint16_t>(m.chamber_decidegrees), 2);
  PutLe(out, m.retired_from, 8);
  return out;
}

std::vector<uint8_t> EncodePayload(const FaultReport& m) {
  std::vector<uint8_t> out;
  out.push_back(static_cast<uint8_t>(m.code));
  PutLe(out, m.index, 8);
  const size_t n = std::min(m.message.size(), kMaxFaultMessage);
  out.insert(out.end(), m.message.begin(), m.message.begin() + static_cast<long>(n));
  return out;
}

std::vector<uint8_t> EncodeAckPayload(const CreditReport& m) {
  std::vector<uint8_t> out;
  PutLe(out, m.exec_lo, 2);
  PutLe(out, m.free, 2);
  out.push_back(static_cast<uint8_t>(m.state));
  if (!m.sack.empty()) {
    const size_t n = std::min(m.sack.size(), kMaxSackRanges);
    out.push_back(static_cast<uint8_t>(n));
    for (size_t k = 0; k < n; ++k) {
      PutLe(out, m.sack[k].begin_lo, 2);
      PutLe(out, m.sack[k].end_lo, 2);
    }
  }
  return out;
}

std::vector<uint8_t> EncodePongPayload(const CreditReport& m,
                                       const std::optional<PongStatus>& status) {
  std::vector<uint8_t> out;
  PutLe(out, m.recv_lo, 2);
  std::vector<uint8_t> rest = EncodeAckPayload(m);
  out.insert(out.end(), rest.begin(), rest.end());
  if (status) {
    if (m.sack.empty()) out.push_back(0);  // the run count, so that the status can follow
    out.push_back(static_cast<uint8_t>(status->plate));
    PutLe(out, status->reports_begin, 4);
    PutLe(out, status->reports_end, 4);
  }
  return out;
}

std::vector<uint8_t> EncodePayload(const PingRequest& m) {
  std::vector<uint8_t> out;
  if (m.report_next) PutLe(out, *m.report_next, 4);
  return out;
}

std::vector<uint8_t> EncodePayload(const MachineReport& m) {
  std::vector<uint8_t> out;
  PutLe(out, m.number, 4);
  out.push_back(m.kind);
  if (m.kind == static_cast<uint8_t>(ReportKind::kRoadMeasured)) {
    PutLe(out, m.road.index, 8);
    PutLe(out, m.road.z_um, 4);
    PutLe(out, m.road.thickness_um, 2);
    PutLe(out, m.road.commanded_width_um, 2);
    PutLe(out, m.road.flow_nl_s, 2);
    PutLe(out, m.road.measured_width_um, 2);
  }
  return out;
}

bool PeekVersion(std::span<const uint8_t> p, uint8_t& major, uint8_t& minor) {
  if (p.size() < 6 || std::memcmp(p.data(), kHelloMagic, 4) != 0) return false;
  major = p[4];
  minor = p[5];
  return true;
}

bool DecodePayload(std::span<const uint8_t> p, Hello& m) {
  if (!PeekVersion(p, m.major, m.minor)) return false;
  ByteReader r(p.subspan(6));
  uint8_t flags = 0;
  if (!r.U32(m.nonce) || !r.U64(m.base) || !r.U8(flags)) return false;
  m.new_program = (flags & 1) != 0;
  return true;
}

bool DecodePayload(std::span<const uint8_t> p, HelloReply& m) {
  if (!PeekVersion(p, m.major, m.minor)) return false;
  ByteReader r(p.subspan(6));
  uint8_t accepted = 0, state = 0, id_len = 0;
  if (!r.U8(accepted) || !r.U32(m.nonce) || !r.U16(m.capacity) || !r.U8(m.max_payload) ||
      !r.U8(m.units) || !r.U32(m.resolution_nm) || !r.U64(m.exec_next) || !r.U64(m.recv_next) ||
      !r.U8(state) || !r.U8(id_len)) {
    return false;
  }
  std::string_view id;
  if (accepted > 1 || !ValidState(state) || id_len > kMaxMachineId || !r.Text(id_len, id) ||
      !r.U16(m.urgent_next)) {
    return false;
  }
  m.accepted = accepted == 1;
  m.state = static_cast<MachineState>(state);
  m.machine_id.assign(id);
  m.reports_end.reset();
  if (uint32_t end = 0; r.U32(end)) m.reports_end = end;  // 1.2
  return true;
}

bool DecodePayload(std::span<const uint8_t> p, UrgentRequest& m) {
  ByteReader r(p);
  uint8_t op = 0;
  if (!r.U8(op) || !ValidOp(op)) return false;
  m.op = static_cast<UrgentOp>(op);
  m.next_index = 0;
  return m.op != UrgentOp::kAbort || r.U64(m.next_index);
}

bool DecodePayload(std::span<const uint8_t> p, UrgentAck& m) {
  ByteReader r(p);
  uint8_t op = 0, state = 0, fault = 0;
  if (!r.U8(op) || !r.U8(state) || !r.U8(fault) || !r.U64(m.exec_next) || !r.U64(m.recv_next) ||
      !r.U16(m.free) || !r.I16(m.liquefier_decidegrees) || !r.I16(m.chamber_decidegrees) ||
      !r.U64(m.retired_from)) {
    return false;
  }
  if (!ValidOp(op) || !ValidState(state) || !ValidFault(fault)) return false;
  m.op = static_cast<UrgentOp>(op);
  m.state = static_cast<MachineState>(state);
  m.fault = static_cast<FaultCode>(fault);
  return true;
}

bool DecodePayload(std::span<const uint8_t> p, FaultReport& m) {
  ByteReader r(p);
  uint8_t code = 0;
  if (!r.U8(code) || !ValidFault(code) || !r.U64(m.index)) return false;
  std::string_view text;
  if (r.remaining() > kMaxFaultMessage || !r.Text(r.remaining(), text)) return false;
  m.code = static_cast<FaultCode>(code);
  m.message.assign(text);
  return true;
}

namespace {

// The ACK fields after recv_lo, then the selective acknowledgement; `runs_counted` tells whether
// a run count was there (a 1.2 PONG's status follows it).
bool ReadCredit(ByteReader& r, uint16_t seq, CreditReport& m, bool& runs_counted) {
  uint8_t state = 0;
  if (!r.U16(m.exec_lo) || !r.U16(m.free) || !r.U8(state) || !ValidState(state)) return false;
  m.recv_lo = seq;
  m.state = static_cast<MachineState>(state);
  m.sack.clear();
  runs_counted = false;
  uint8_t n = 0;
  if (r.remaining() == 0) return true;  // protocol 1.0, or nothing held beyond recv
  if (!r.U8(n) || n > kMaxSackRanges) return false;
  runs_counted = true;
  for (uint8_t k = 0; k < n; ++k) {
    SackRange range;
    if (!r.U16(range.begin_lo) || !r.U16(range.end_lo)) return false;
    m.sack.push_back(range);
  }
  return true;
}

}  // namespace

bool DecodeAckPayload(std::span<const uint8_t> p, uint16_t seq, CreditReport& m) {
  ByteReader r(p);
  bool runs_counted = false;
  return ReadCredit(r, seq, m, runs_counted);
}

bool DecodePongPayload(std::span<const uint8_t> p, CreditReport& m,
                       std::optional<PongStatus>* status) {
  if (status) status->reset();
  ByteReader r(p);
  uint16_t recv_lo = 0;
  bool runs_counted = false;
  if (!r.U16(recv_lo) || !ReadCredit(r, recv_lo, m, runs_counted)) return false;
  if (!status || !runs_counted || r.remaining() < 9) return true;
  uint8_t plate = 0;
  PongStatus s;
  if (!r.U8(plate) || !r.U32(s.reports_begin) || !r.U32(s.reports_end) ||
      s.reports_begin > s.reports_end) {
    return false;
  }
  // A plate state a later minor version defines is one this host does not know.
  s.plate = plate <= static_cast<uint8_t>(PlateState::kOccupied) ? static_cast<PlateState>(plate)
                                                                 : PlateState::kUnknown;
  *status = s;
  return true;
}

bool DecodePayload(std::span<const uint8_t> p, PingRequest& m) {
  ByteReader r(p);
  m.report_next.reset();
  if (uint32_t next = 0; r.U32(next)) m.report_next = next;
  return true;
}

bool DecodePayload(std::span<const uint8_t> p, MachineReport& m) {
  ByteReader r(p);
  if (!r.U32(m.number) || !r.U8(m.kind)) return false;
  m.road = {};
  if (m.kind != static_cast<uint8_t>(ReportKind::kRoadMeasured)) return true;
  return r.U64(m.road.index) && r.U32(m.road.z_um) && r.U16(m.road.thickness_um) &&
         r.U16(m.road.commanded_width_um) && r.U16(m.road.flow_nl_s) &&
         r.U16(m.road.measured_width_um);
}

}  // namespace fdm::hwlink
