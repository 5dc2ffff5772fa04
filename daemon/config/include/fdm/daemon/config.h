// fdmd's configuration: one JSON file (comments allowed) with the state directory, the API's
// socket, the machines and the queue policy. Every key carries its unit in its name
// (`envelope_mm`, `heartbeat_ms`, `max_parts_mib`); docs/CONFIG.md describes each one.
//
// Checking is strict and complete: unknown keys, duplicate keys, wrong types, values outside
// their range, duplicate machine names and paths that cannot be used are all mistakes, and every
// mistake in the file is reported, not only the first, each with its key path and the line it is
// on ("machines[1].baud: 12345 is not a supported rate"). Relative paths are resolved against the
// folder of the configuration file; device paths must be absolute.
//
// Thread-safety: value types and pure functions.
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "fdm/common/result.h"

namespace fdm::daemon {

// The configuration file is read with this bound.
inline constexpr uint64_t kConfigInputLimitBytes = uint64_t{1} << 20;  // 1 MiB
inline constexpr size_t kMaxMachines = 64;

// The machine link's settings (hwlink's HostConfig and SerialOptions).
struct LinkSettings {
  uint16_t window_frames = 32;  // frames in flight before an acknowledgement (the link's default)
  std::chrono::milliseconds heartbeat{250};
  std::chrono::milliseconds link_timeout{3000};  // silence after which the link is lost
  std::chrono::milliseconds retransmit_initial{200};
  std::chrono::milliseconds reconnect_max{5000};
};

struct MachineConfig {
  std::string name;    // [A-Za-z0-9_.-], 1 to 64 characters, not starting with '.'
  std::string device;  // an absolute device path, or "usb-serial:SERIAL"
  uint32_t baud = 250000;
  LinkSettings link;
  std::string profile;                     // a calibration profile's name
  std::array<double, 3> envelope_mm = {};  // x, y, z
};

struct ApiConfig {
  std::string socket;                // absolute path of the Unix socket
  std::optional<uint16_t> tcp_port;  // loopback only
  std::string token_file;            // absolute; set exactly when tcp_port is
};

// The largest queue.max_parts_mib a configuration may set (the smallest is 1).
inline constexpr int64_t kMostMaxPartsMib = 4096;

struct QueuePolicy {
  // A job starts after another on the same machine only once the plate is confirmed clear.
  bool require_plate_clear = true;
  // A machine whose plate sensor reports the plate clear (link protocol 1.2) confirms it as the
  // operator's command does.
  bool plate_sensor_confirms_clear = true;
  // A job submitted without a start time waits until this local time of day (minutes after
  // midnight); none: it may start at once.
  std::optional<std::chrono::minutes> default_not_before;
  uint64_t max_parts_bytes = uint64_t{256} << 20;  // all of one job's parts together
};

struct Config {
  std::string file;             // the configuration file, absolute
  std::string state_directory;  // absolute
  // The calibration database (fdmctl calib's) whose profiles plan the machines' roads, absolute;
  // empty: the built-in defaults, which know only their own profile.
  std::string calibration_db;
  ApiConfig api;
  QueuePolicy queue;
  std::vector<MachineConfig> machines;  // in the file's order; names are unique

  // The machine named `name`, or null.
  const MachineConfig* FindMachine(std::string_view name) const;
};

// One mistake: where it is and what is wrong.
struct ConfigMistake {
  std::string key_path;  // "machines[1].baud"; "" for the document itself
  int line = 0;          // 1-based; 0 when unknown
  std::string message;   // "12345 is not a supported rate (...)"

  // "FILE:LINE: KEY: MESSAGE", leaving out what is unknown.
  std::string Format(std::string_view file) const;
};

struct ConfigCheck {
  std::optional<Config> config;         // set exactly when there are no mistakes
  std::vector<ConfigMistake> mistakes;  // in the order of the file
};

// Checks the text of a configuration file. `file` names it in messages and its folder resolves
// relative paths. REQUIRES: `file` is absolute.
ConfigCheck ParseConfig(std::string_view text, const std::string& file);

// Reads (bounded by kConfigInputLimitBytes) and checks `path`. NotFound when it cannot be read,
// OutOfRange when it is too large, DataError with every mistake, one per line.
Result<Config> LoadConfig(const std::string& path);

// The baud rates a machine may use.
std::span<const uint32_t> SupportedBaudRates();

}  // namespace fdm::daemon
