// MachineRunner: one machine's queue and link. It holds the machine's serial transport and host
// session, starts the ready job the job store says is next (priority, age, start time, the
// plate-clear gate), streams its program, records a checkpoint at least once per z step, and
// moves the job through printing, paused, done, interrupted and cancelled as the machine
// reports:
//
// - Pause stops submitting at the next z step and the job is paused once the machine has
//   executed everything before it; resume goes on from there. A machine fault (filament out, a
//   heater) pauses the job; resume sends the machine RESUME.
// - Cancel aborts on the machine through the link's urgent lane, ahead of every queued command;
//   the job is cancelled once the machine confirms.
// - A lost link reconnects and resumes by itself (the session's handshake). A machine that lost
//   its state (power) fails the session: the job becomes interrupted, and resume rebuilds it from
//   the first z step not completed, after the program's homing and heating.
// - A drive that lays material (a test road, a program) marks the plate not clear, so the next
//   job waits for it to be confirmed clear again.
// - A machine with a plate sensor (protocol 1.2) confirms the plate clear when it reports it
//   clear with no build on the machine, and holds the next job while it reports a part there.
// - A drive program with a calibration run collects the machine's road measurements of the
//   program (protocol 1.2 reports) and records them in the run once the last has arrived.
// - At start, an interrupted job of the machine (fdmd was killed while it printed) is resumed
//   from the machine's own account if the machine still holds its program, and stays
//   interrupted otherwise.
//
// The runner's work runs on its transport's strand of the daemon's one I/O context for links;
// while the device is absent (fdmd started without it), a retry thread opens it with back-off
// and the runner answers from the store.
//
// Thread-safety: every public member may be called from any thread.
#pragma once

#include <memory>
#include <optional>
#include <string>

#include "fdm/daemon/config.h"
#include "fdm/jobstore/job_store.h"
#include "fdm/routes/daemon_control.h"
#include "job_events.h"
#include "measurement_sink.h"

namespace boost::asio {
class io_context;
}  // namespace boost::asio

namespace fdm::fdmd {

struct RunnerOptions {
  const daemon::MachineConfig* machine = nullptr;  // REQUIRES: outlives the runner
  std::string state_directory;
  bool require_plate_clear = true;
  JobEvents* events = nullptr;  // REQUIRES: not null, outlives the runner
  jobstore::JobStoreOptions store;
  // The daemon's I/O context that carries every machine's link (the runner's loop runs on it).
  // REQUIRES: not null, outlives the runner.
  boost::asio::io_context* io = nullptr;
  // The head speed the machine's flow tables assume (its profile's), for drive's test roads.
  double head_speed_mm_s = 20.32;
  // A machine's plate sensor reporting the plate clear confirms it as the operator does.
  bool plate_sensor_opens_gate = true;
  // Where a calibration block's measurements go; null: drive refuses a calibration run.
  MeasurementSink* measurements = nullptr;
};

class MachineRunner {
 public:
  // Opens the runner's own connection to the job store and starts the link (a device that is
  // not there yet is retried in the background).
  static Result<std::unique_ptr<MachineRunner>> Start(RunnerOptions options);
  ~MachineRunner();  // Stop()
  MachineRunner(const MachineRunner&) = delete;
  MachineRunner& operator=(const MachineRunner&) = delete;

  // The queue policy's plate-clear gate, changed by a reload of the configuration.
  void SetRequirePlateClear(bool required);
  void SetPlateSensorOpensGate(bool opens);
  // Looks for a job to start now (a submission, a plate confirmed clear, a job made ready).
  void Wake();
  // As DaemonControl's. NotFound when the job is not this machine's build in progress (the
  // daemon then acts on the store itself).
  Status Pause(jobstore::JobId id, std::string_view actor);
  Status Resume(jobstore::JobId id, std::string_view actor);
  Status Cancel(jobstore::JobId id, std::string_view actor);

  // As DaemonControl's.
  Result<routes::DriveResult> Drive(const routes::DriveRequest& request);

  routes::MachineState State() const;
  std::optional<routes::JobProgress> Progress(jobstore::JobId id) const;

  // For shutdown: asks a printing build to pause at its next safe point.
  void PauseForShutdown();
  // True unless the runner's loop has not run for 10 s (it turns at least once a heartbeat;
  // a probe posted here makes an idle one turn). Never waits for the loop.
  bool Responsive();
  // True when no build of the machine is printing (none, or paused).
  bool Paused();
  // Stops the link; a build still printing stays printing in the store (it becomes interrupted
  // at the next start, which asks the machine where it is). Idempotent.
  void Stop();

  struct Impl;

 private:
  explicit MachineRunner(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace fdm::fdmd
