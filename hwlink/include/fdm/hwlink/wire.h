// The machine link's wire constants: frame layout, frame types, protocol version, urgent
// operations, machine states and fault codes. Shared by the codec, both sessions, the simulator
// and the tests; docs/PROTOCOL.md describes each value. Constants only, no state.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <string_view>

namespace fdm::hwlink {

// Time in the link is always an input: sessions are given the current time, never read a clock.
using Clock = std::chrono::steady_clock;
using TimePoint = Clock::time_point;
using Duration = Clock::duration;
inline constexpr TimePoint kNever = TimePoint::max();

// Frame layout: SYNC LEN TYPE SEQ_LO SEQ_HI PAYLOAD[LEN] CRC32 (little-endian).
// The CRC covers LEN through the end of the payload. After SYNC every byte equal to kSync or
// kEscape is sent as kEscape followed by the byte XOR kEscapeXor (HDLC), so a sync byte on the
// wire always starts a frame. Sizes below are before escaping.
inline constexpr uint8_t kSync = 0x7E;
inline constexpr uint8_t kEscape = 0x7D;
inline constexpr uint8_t kEscapeXor = 0x20;
inline constexpr size_t kHeaderSize = 5;
inline constexpr size_t kCrcSize = 4;
inline constexpr size_t kFrameOverhead = kHeaderSize + kCrcSize;
inline constexpr size_t kMaxPayload = 240;
inline constexpr size_t kMaxFrameSize = kFrameOverhead + kMaxPayload;
// The longest a frame can be on the wire: every byte after SYNC escaped.
inline constexpr size_t kMaxWireFrameSize = 1 + 2 * (kMaxFrameSize - 1);

// Protocol version. A different major version is refused at the handshake.
inline constexpr uint8_t kProtocolMajor = 1;
// 1.1: ACK, NAK and PONG carry selective acknowledgements; the machine keeps DATA frames that
// arrive beyond a gap.
// 1.2: PONG carries the plate's state and the machine's report numbers, PING the next report the
// host wants, and REPORT frames carry what the machine measured (the roads it gauged).
inline constexpr uint8_t kProtocolMinor = 2;
// The first four bytes of HELLO and HELLO_REPLY ("FDML"); never change with the version.
inline constexpr uint8_t kHelloMagic[4] = {'F', 'D', 'M', 'L'};

// What a frame carries. Host-to-machine types are below 0x80, machine-to-host ones above.
enum class FrameType : uint8_t {
  kHello = 0x01,       // host: version, nonce, lowest index the host can send
  kData = 0x02,        // host: commands; SEQ = low 16 bits of the first command's index
  kUrgent = 0x03,      // host: pause, resume, abort, status; SEQ = urgent sequence
  kPing = 0x04,        // host: heartbeat; SEQ = token echoed by PONG
  kHelloReply = 0x81,  // machine: version, identity, buffer, units, indices
  kAck = 0x82,         // machine: SEQ = low 16 bits of the next index expected; credits
  kNak = 0x83,         // machine: as ACK, and "a frame was lost: resend from SEQ"
  kUrgentAck = 0x84,   // machine: urgent operation done; full indices and status
  kPong = 0x85,        // machine: heartbeat answer with the ACK fields
  kFault = 0x86,       // machine: a fault report; SEQ = fault number
  kReport = 0x87,      // machine (1.2): a numbered report; SEQ = low 16 bits of its number
};

// Returns "DATA", "ACK", ... or "UNKNOWN".
std::string_view FrameTypeName(FrameType type);

// Operations of the urgent lane: they bypass the command queue and the credits.
enum class UrgentOp : uint8_t { kPause = 1, kResume = 2, kAbort = 3, kStatus = 4 };
std::string_view UrgentOpName(UrgentOp op);

// What the machine is doing, as reported in ACK, PONG and URGENT_ACK.
enum class MachineState : uint8_t { kIdle = 0, kRunning = 1, kPaused = 2, kFault = 3 };
std::string_view MachineStateName(MachineState state);

// Why a machine stopped. Carried by FAULT frames.
enum class FaultCode : uint8_t {
  kNone = 0,
  kOverTemperature = 1,
  kHeaterFailure = 2,
  kAxisLimit = 3,
  kFilamentOut = 4,
  kInvalidCommand = 5,     // a DATA frame held a command the machine cannot decode
  kProtocolViolation = 6,  // the host sent beyond its credits
  kEmergencyStop = 7,
};
std::string_view FaultCodeName(FaultCode code);

// What the machine's plate sensor says (1.2, in PONG). A machine without one reports kUnknown.
enum class PlateState : uint8_t { kUnknown = 0, kClear = 1, kOccupied = 2 };
std::string_view PlateStateName(PlateState state);  // "unknown", "clear", "occupied"

// What a REPORT frame carries (1.2). A host skips kinds it does not know.
enum class ReportKind : uint8_t { kRoadMeasured = 1 };

// The unit code of HELLO_REPLY: command lengths are integer micrometres.
inline constexpr uint8_t kUnitsMicrometres = 0;

}  // namespace fdm::hwlink
