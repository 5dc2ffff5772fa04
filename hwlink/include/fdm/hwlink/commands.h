// The machine program's commands and their wire encoding. The road planner emits these; a DATA
// frame carries several, back to back (each is self-delimiting). Lengths are integer
// micrometres, temperatures tenths of a degree Celsius, flow thousandths of a cubic millimetre
// per second. Encoding is stateless: a command decodes without knowing the ones before it.
// Pure functions on values; thread-safe.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <variant>
#include <vector>

#include "fdm/common/result.h"
#include "fdm/common/status.h"

namespace fdm::hwlink {

// Command opcodes, the first byte of each encoded command.
enum class Opcode : uint8_t {
  kHome = 0x01,
  kSetTemperature = 0x02,
  kZStep = 0x03,
  kRoad = 0x04,
  kTravel = 0x05,
  kDwell = 0x06,
  kEnd = 0x07,
};

// Axis bits of Home::axes.
inline constexpr uint8_t kAxisX = 1, kAxisY = 2, kAxisZ = 4;

// A point on the build plane, micrometres.
struct PointUm {
  int32_t x = 0;
  int32_t y = 0;
  friend bool operator==(const PointUm&, const PointUm&) = default;
};

// Homes the axes in `axes` (kAxisX | kAxisY | kAxisZ).
struct Home {
  uint8_t axes = kAxisX | kAxisY | kAxisZ;
  friend bool operator==(const Home&, const Home&) = default;
};

// Which heater a temperature is for.
enum class Heater : uint8_t { kLiquefier = 0, kChamber = 1 };

// Sets a heater's target; with `wait` the machine holds the queue until it is reached.
struct SetTemperature {
  Heater heater = Heater::kLiquefier;
  uint16_t target_decidegrees = 0;  // 2700 = 270.0 C
  bool wait = false;
  friend bool operator==(const SetTemperature&, const SetTemperature&) = default;
};

// Moves the platform to the next layer: `z_um` is the top of the layer to be deposited and
// `thickness_um` its thickness (the distance to the previous top of that region).
struct ZStep {
  uint32_t z_um = 0;
  uint16_t thickness_um = 0;
  friend bool operator==(const ZStep&, const ZStep&) = default;
};

// Deposits a road from the current position through `points` (1..255), at road width
// `width_um` and volumetric flow `flow_nl_s` (nanolitres = 0.001 mm^3 per second). The head
// moves at the machine's head speed, the profile's the program was planned for; the flow
// decides the width laid, and `width_um` is the width the planner aimed at.
struct Road {
  uint16_t width_um = 0;
  uint16_t flow_nl_s = 0;
  std::vector<PointUm> points;
  friend bool operator==(const Road&, const Road&) = default;
};

// Moves without depositing to `to` at `speed_dmm_s` (tenths of a millimetre per second).
struct Travel {
  PointUm to;
  uint16_t speed_dmm_s = 0;
  friend bool operator==(const Travel&, const Travel&) = default;
};

// Waits `ms` milliseconds.
struct Dwell {
  uint32_t ms = 0;
  friend bool operator==(const Dwell&, const Dwell&) = default;
};

// The program is complete: heaters off, head parked.
struct End {
  friend bool operator==(const End&, const End&) = default;
};

using Command = std::variant<Home, SetTemperature, ZStep, Road, Travel, Dwell, End>;

// The longest encoded command: it must fit one DATA frame.
inline constexpr size_t kMaxCommandSize = 240;

// Appends the encoding of `command` to `out`. InvalidArgument when a road has no points or more
// than 255, OutOfRange when the encoding exceeds kMaxCommandSize (split the road). On failure
// `out` is unchanged.
Status EncodeCommand(const Command& command, std::vector<uint8_t>& out);

// Decodes one command from the start of `bytes` into `command`. Returns the bytes consumed, or
// DataError naming the opcode or field that is malformed.
Result<size_t> DecodeCommand(std::span<const uint8_t> bytes, Command& command);

// Decodes a DATA payload: back-to-back commands, all of it. DataError names the command's
// position in the payload when one is malformed or the payload ends inside one.
Result<std::vector<Command>> DecodeCommands(std::span<const uint8_t> payload);

// One line of text, the command's name and its fields:
// "ROAD width=0.500mm flow=2.400mm3/s (1.000,2.000) (3.000,4.000)".
std::string FormatCommand(const Command& command);

// "HOME", "SET_TEMPERATURE", ...: the name FormatCommand and decoding errors use.
std::string_view CommandName(const Command& command);

}  // namespace fdm::hwlink
