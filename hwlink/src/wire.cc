#include "fdm/hwlink/wire.h"

namespace fdm::hwlink {

std::string_view FrameTypeName(FrameType type) {
  switch (type) {
    case FrameType::kHello:
      return "HELLO";
    case FrameType::kData:
      return "DATA";
    case FrameType::kUrgent:
      return "URGENT";
    case FrameType::kPing:
      return "PING";
    case FrameType::kHelloReply:
      return "HELLO_REPLY";
    case FrameType::kAck:
      return "ACK";
    case FrameType::kNak:
      return "NAK";
    case FrameType::kUrgentAck:
      return "URGENT_ACK";
    case FrameType::kPong:
      return "PONG";
    case FrameType::kFault:
      return "FAULT";
    case FrameType::kReport:
      return "REPORT";
  }
  return "UNKNOWN";
}

std::string_view UrgentOpName(UrgentOp op) {
  switch (op) {
    case UrgentOp::kPause:
      return "PAUSE";
    case UrgentOp::kResume:
      return "RESUME";
    case UrgentOp::kAbort:
      return "ABORT";
    case UrgentOp::kStatus:
      return "STATUS";
  }
  return "UNKNOWN";
}

std::string_view MachineStateName(MachineState state) {
  switch (state) {
    case MachineState::kIdle:
      return "idle";
    case MachineState::kRunning:
      return "running";
    case MachineState::kPaused:
      return "paused";
    case MachineState::kFault:
      return "fault";
  }
  return "unknown";
}

std::string_view PlateStateName(PlateState state) {
  switch (state) {
    case PlateState::kUnknown:
      return "unknown";
    case PlateState::kClear:
      return "clear";
    case PlateState::kOccupied:
      return "occupied";
  }
  return "unknown";
}

std::string_view FaultCodeName(FaultCode code) {
  switch (code) {
    case FaultCode::kNone:
      return "none";
    case FaultCode::kOverTemperature:
      return "over-temperature";
    case FaultCode::kHeaterFailure:
      return "heater failure";
    case FaultCode::kAxisLimit:
      return "axis limit";
    case FaultCode::kFilamentOut:
      return "filament out";
    case FaultCode::kInvalidCommand:
      return "invalid command";
    case FaultCode::kProtocolViolation:
      return "protocol violation";
    case FaultCode::kEmergencyStop:
      return "emergency stop";
  }
  return "unknown";
}

}  // namespace fdm::hwlink
