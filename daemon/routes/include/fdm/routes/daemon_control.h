// DaemonControl: what the API's routes ask of the running daemon beyond the job store: the
// machines' live state, a job's progress on its machine, and the operations that reach a build
// in progress (pause, resume, cancel). fdmd's Daemon implements it; the routes never touch a link
// or a worker themselves. Every call returns quickly: the work is handed to the machine's runner,
// and the store records the outcome as it happens.
//
// Thread-safety: every member may be called from any thread.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "fdm/common/result.h"

namespace fdm::routes {

using JobId = int64_t;

// A job's progress on its machine, from the link's reports and the program's layer index.
struct JobProgress {
  JobId job = 0;
  std::string machine;
  uint64_t commands_executed = 0;  // of the program, counted from its start
  uint64_t commands_total = 0;
  uint32_t z_step = 0;  // the z step being built (0-based)
  uint32_t z_steps = 0;
  double elapsed_s = 0.0;         // since the build (or its resume) started, wall time
  double remaining_s = 0.0;       // the program's estimate from the current command on
  int64_t finish_by_unix_ms = 0;  // now + remaining
};

// A machine as its runner sees it now.
// What became of the road measurements a machine reported while it built a calibration run's
// block (drive's program op with `calibration_run`).
struct CalibrationRecording {
  int64_t run = 0;
  uint64_t end_index = 0;  // the program's end on the machine
  // "building", "collecting" (the program is done; its last reports are coming in),
  // "recorded" (the measurements are in the run), "none" (the machine reported none), "failed"
  std::string state = "building";
  size_t measurements = 0;            // recorded in the run
  int64_t first_id = 0, last_id = 0;  // their ids, when recorded
  size_t skipped = 0;  // left out: not of a layer of the block, no width or flow, or too many
  std::string message;
};

struct MachineState {
  std::string name;
  std::string device;
  std::string link;  // "connecting", "connected", "lost", "refused", "failed"
  std::string
      activity;  // "idle", "slicing", "printing", "pausing", "paused", "waiting for plate", ...
  std::optional<JobId> job;  // the job on the machine, if any
  bool plate_clear = false;
  std::string last_error;  // the last link or machine fault, "" when none
  // The link's counters (frames, bytes, retransmissions, CRC errors, round-trip time ...), as
  // name and value, in a fixed order.
  std::vector<std::pair<std::string, double>> link_stats;
  uint64_t exec_next = 0;  // the machine's index: every command below it was executed
  // What the machine's plate sensor says (protocol 1.2): "clear", "occupied", or "unknown"
  // (no sensor, or a machine that does not report it).
  std::string plate_sensor = "unknown";
  // The latest calibration block run through drive with a calibration run, if any.
  std::optional<CalibrationRecording> calibration;
};

// A direct command to a machine (`fdmctl drive`). Lengths in millimetres, speeds in millimetres
// per second, temperatures in degrees Celsius; jogs are relative to where the head is.
struct DriveRequest {
  enum class Op {
    kHome,           // `axes` (1 x, 2 y, 4 z)
    kJog,            // by dx, dy, dz at `speed_mm_s` (x and y; z moves the platform)
    kTemperature,    // `heater` ("liquefier" or "chamber") to `target_c`, waiting if `wait`
    kExtrude,        // a test road of `length_mm` along +x from the head, `width_mm` wide and
                     // `thickness_mm` thick, at the profile's flow for them
    kProgram,        // a program file on the server, or z steps `from_step`..`to_step` of it
                     // (1-based, inclusive) after its homing and heating
    kEmergencyStop,  // the urgent lane's abort, ahead of every queued command
  };
  Op op = Op::kHome;
  uint8_t axes = 7;
  double dx_mm = 0.0, dy_mm = 0.0, dz_mm = 0.0;
  double speed_mm_s = 20.0;
  std::string heater = "liquefier";
  double target_c = 0.0;
  bool wait = false;
  double length_mm = 20.0, width_mm = 0.5, thickness_mm = 0.254;
  std::string program_path;
  std::optional<uint32_t> from_step, to_step;
  // kProgram: the machine's road measurements of the program (a calibration block) go into this
  // calibration run.
  std::optional<int64_t> calibration_run;
};

// What a drive command queued: the machine's indices [first_index, end_index) (the machine's
// `exec_next` reaching end_index means it is done), and what was done in words.
struct DriveResult {
  uint64_t first_index = 0;
  uint64_t end_index = 0;
  std::string message;
};

class DaemonControl {
 public:
  virtual ~DaemonControl() = default;

  // The store changed in a way a runner may act on: a job was submitted or queued again, a plate
  // was confirmed clear, a start time was set.
  virtual void Wake() = 0;

  // Pauses a printing job at the next safe point (the end of a z step). FailedPrecondition naming
  // the job's state unless it is printing; NotFound for an unknown job. `actor` is who asked (the
  // request's "actor", else "api"), for the events the change records.
  virtual Status Pause(JobId id, std::string_view actor) = 0;
  // Continues a paused job, or an interrupted one from its last completed z step (the operator
  // has confirmed the machine and the part are fit to go on). FailedPrecondition otherwise.
  virtual Status Resume(JobId id, std::string_view actor) = 0;
  // Cancels a job in any unfinished state; a build in progress is aborted on the machine first
  // (the link's urgent lane). FailedPrecondition for a finished job.
  virtual Status Cancel(JobId id, std::string_view actor) = 0;

  // Drives machine `name` directly. Only while no job is on it (FailedPrecondition naming the
  // job), except the emergency stop, which also interrupts a build in progress. NotFound for an
  // unknown machine, Unavailable while its link is down, InvalidArgument naming a value out of
  // range (a jog without a known position: home first).
  virtual Result<DriveResult> Drive(const std::string& name, const DriveRequest& request) = 0;

  virtual std::vector<MachineState> Machines() = 0;
  // The progress of a job on a machine now; none when it is not on one.
  virtual std::optional<JobProgress> Progress(JobId id) = 0;
  // The build-time estimate of a sliced job's program, in seconds; none before it is sliced.
  virtual std::optional<double> EstimatedBuildSeconds(JobId /*id*/) { return std::nullopt; }
};

}  // namespace fdm::routes
