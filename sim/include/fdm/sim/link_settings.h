// LinkSettings: how `fdm-sim serve` serves its link: the machine session's identity and buffer
// sizes, the line's baud rate (a pty ignores it, so the simulator paces its reads and writes to
// it, 10 bits a byte), how fast simulated time runs against the wall clock, and the faults to
// inject. Filled from the config file's `link` object (ParseLinkJson) and then from flags; the
// keys and flags are listed in docs/SIMULATOR.md ("Serving a link"). Every key names its unit.
//
// Errors name the key (`link.baud_bits_per_s`) or the flag (`--baud`) and the value: DataError
// for the config file, InvalidArgument for a flag.
//
// Thread-safety: value types; the parsers are pure.
#pragma once

#include <chrono>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "fdm/common/result.h"
#include "fdm/hwlink/commands.h"
#include "fdm/hwlink/machine_session.h"

namespace fdm::sim {

// Which way line noise (bit errors, dropped bytes) is applied.
enum class LineDirection : uint8_t { kBoth, kToMachine, kToHost };
std::string_view LineDirectionName(LineDirection d);

// Noise on the line, per direction. Rates are probabilities: per bit, per byte.
struct LineNoise {
  double bit_error_rate = 0.0;  // per bit, in [0, 0.1]
  double drop_rate = 0.0;       // per byte, in [0, 0.5]
  LineDirection direction = LineDirection::kBoth;
  bool active() const { return bit_error_rate > 0.0 || drop_rate > 0.0; }
};

// The faults that happen at a moment rather than as a rate.
enum class FaultKind : uint8_t {
  kDisconnect,       // the pty master closes (a USB adapter unplugged) and returns after `lasts`
  kMute,             // the machine reads but never replies (for `lasts`, or until cleared)
  kStall,            // the machine stops draining its queue (for `lasts`, or until cleared)
  kPowerLoss,        // queue, indices and motion state lost; power returns after `lasts`
  kFilamentOut,      // roads fault (FAULT 4) once `after_mm3` more has been laid
  kHeaterLiquefier,  // the liquefier heater fails (FAULT 2 at the next road or wait)
  kHeaterChamber,    // the chamber heater fails
};
std::string_view FaultKindName(FaultKind kind);           // "disconnect", "power-loss", ...
Result<FaultKind> ParseFaultKind(std::string_view name);  // InvalidArgument listing the kinds

// A fault and when it strikes: at a wall time since serving began, or once this many bytes
// have crossed the link (both ways), or now (neither).
struct FaultSpec {
  FaultKind kind = FaultKind::kDisconnect;
  std::optional<double> at_s;             // wall seconds since serving began
  std::optional<uint64_t> after_bytes;    // bytes read plus bytes written on the pty
  std::optional<hwlink::Duration> lasts;  // disconnect, power loss: default 500 ms; mute and
                                          // stall: until cleared when absent
  double after_mm3 = 0.0;                 // filament-out: volume still laid before it runs out
};

// "KIND@WHEN[+DURATION]", the form of --fault: "disconnect@4000bytes+300ms", "stall@1.5s",
// "power-loss@2s+1s", "filament-out@0s". WHEN is a duration (wall time since serving began) or
// a byte count with "bytes". InvalidArgument naming `flag` and the part that is wrong.
Result<FaultSpec> ParseFaultFlag(const std::string& flag, std::string_view text);

struct LinkSettings {
  hwlink::MachineConfig machine;  // machine_id, capacity, max_payload, link_timeout
  uint32_t baud = 250000;         // pacing of the pty, 10 bits a byte
  // Simulated seconds per wall second; +infinity runs as fast as possible (--speed max).
  double speed = 1.0;
  // At --speed max simulated time stands still while the queue is empty, so an empty queue
  // while building counts as an underrun only once it has lasted this long in wall time.
  hwlink::Duration underrun_after = std::chrono::milliseconds(100);
  LineNoise noise;
  std::vector<FaultSpec> faults;
  uint64_t seed = 1;  // of the noise's random streams
  // Protocol 1.2 reports. A plate sensor reports the plate occupied from the first road laid
  // until the "plate-clear" control request (the part taken off); without one the plate is
  // reported unknown. A road gauge measures every road laid and reports its width.
  bool plate_sensor = false;
  bool road_gauge = false;

  bool max_speed() const { return speed == std::numeric_limits<double>::infinity(); }
};

// Applies the JSON text of the config file's `link` object to `settings`. `source` names the
// file for messages ("sim.json"). DataError naming the key and value for an unknown key, a
// value of the wrong type or out of its range, or JSON that does not parse.
Status ApplyLinkJson(std::string_view json, std::string_view source, LinkSettings& settings);

// One fault as a JSON object ({"kind": "stall", "lasts_ms": 2000}; keys kind, at_s,
// after_bytes, lasts_ms, after_mm3), as in the config file's `link.faults` and the control
// socket's "fault" request. DataError naming `source` and the key.
Result<FaultSpec> ParseFaultJson(std::string_view json, std::string_view source);

// Parsers shared by flags, the config file and the control socket. `name` is the flag or key
// for messages; `flag` chooses InvalidArgument (a flag) or DataError (a file's key).
struct ValueSource {
  std::string name;  // "--speed", "link.speed_factor"
  bool flag = true;
  Status Error(std::string_view problem) const;  // "NAME: problem"
};
// A duration with its unit: "250ms", "1.5s", "2min". Non-negative, at most a day.
Result<hwlink::Duration> ParseDurationValue(const ValueSource& where, std::string_view text);
// A positive number or "max".
Result<double> ParseSpeedValue(const ValueSource& where, std::string_view text);
// An integer in [lo, hi].
Result<uint64_t> ParseCountValue(const ValueSource& where, std::string_view text, uint64_t lo,
                                 uint64_t hi);
// A probability in [0, hi].
Result<double> ParseRateValue(const ValueSource& where, std::string_view text, double hi);
Result<LineDirection> ParseDirectionValue(const ValueSource& where, std::string_view text);
// The bounds the parsers check, shared with --help.
inline constexpr uint32_t kMinBaud = 300, kMaxBaud = 4000000;
inline constexpr double kMaxBitErrorRate = 0.1, kMaxDropRate = 0.5;
inline constexpr size_t kMaxMachineIdBytes = 64;
inline constexpr uint16_t kMaxQueueCommands = 16384;
inline constexpr uint8_t kMinReceiveBufferBytes = 32;
inline constexpr size_t kMaxFaults = 64;

// A machine id: 1 to 64 bytes of printable ASCII.
Status CheckMachineId(const ValueSource& where, std::string_view id);

}  // namespace fdm::sim
