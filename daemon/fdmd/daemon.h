// Daemon: fdmd's work behind its API: the slicing worker, one runner per configured machine, and
// the operations the API's routes ask for (DaemonControl), each sent to whoever holds the job:
// the worker while it is sliced, its machine's runner once it is ready or on the machine, the job
// store otherwise. Every change is an event on the API's event topic.
//
// Every machine's link runs on one I/O context of the daemon's, on one thread, however many
// machines there are.
//
// Starting recovers the store first (a job that was slicing is queued again, one that was
// printing becomes interrupted) and then starts the runners, which ask their machines where
// they are.
//
// Thread-safety: every public member may be called from any thread.
#pragma once

#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "calibration_recorder.h"
#include "fdm/daemon/config.h"
#include "fdm/pipeline/calibdb_profile.h"
#include "fdm/routes/daemon_control.h"
#include "job_events.h"
#include "machine_runner.h"
#include "slicing_worker.h"

namespace fdm::fdmd {

struct DaemonOptions {
  jobstore::JobStoreOptions store;
  int slicing_threads = 0;
  // Where start-up notes go (the recovered jobs), one line each.
  std::function<void(std::string_view)> log;
};

class Daemon final : public routes::DaemonControl {
 public:
  // Loads every machine's calibrated profile (NotFound naming the machine and the profile),
  // recovers the store and starts the worker and the runners.
  static Result<std::unique_ptr<Daemon>> Start(const daemon::Config& config,
                                               std::shared_ptr<api::EventTopic> topic,
                                               DaemonOptions options = {});
  ~Daemon() override;

  void Wake() override;
  Status Pause(routes::JobId id, std::string_view actor) override;
  Status Resume(routes::JobId id, std::string_view actor) override;
  Status Cancel(routes::JobId id, std::string_view actor) override;
  Result<routes::DriveResult> Drive(const std::string& name,
                                    const routes::DriveRequest& request) override;
  std::vector<routes::MachineState> Machines() override;
  std::optional<routes::JobProgress> Progress(routes::JobId id) override;
  std::optional<double> EstimatedBuildSeconds(routes::JobId id) override;

  // SIGTERM: pauses every printing build at its next safe point, waiting at most `timeout` in
  // all; then stops the worker and the runners. True when every build reached its safe point.
  bool Shutdown(std::chrono::milliseconds timeout);

  // A reloaded configuration's queue policy: the plate-clear gate applies from the next job on.
  void SetQueuePolicy(const daemon::QueuePolicy& policy);

  // False when a machine runner's loop has not run for 10 s: what the watchdog proves. Never waits.
  bool Responsive();

  const daemon::Config& config() const { return config_; }

 private:
  Daemon(const daemon::Config& config, std::shared_ptr<api::EventTopic> topic);
  MachineRunner* RunnerOf(routes::JobId id, Status& status);

  const daemon::Config config_;
  JobEvents events_;
  CalibrationRecorder recorder_;  // the machines' measurements of calibration blocks
  std::map<std::string, pipeline::CalibratedProfile, std::less<>> profiles_;
  std::mutex store_mu_;
  std::optional<jobstore::JobStore> store_;  // for the operations on jobs no one holds
  struct LinkLoop;  // the I/O context of every machine's link and its one thread
  std::unique_ptr<LinkLoop> links_;
  std::unique_ptr<SlicingWorker> worker_;
  std::mutex estimates_mu_;
  // Each program's estimate, read once from its header and kept with the file's time, so a job
  // sliced again (its program rewritten) is read again.
  struct Estimate {
    std::filesystem::file_time_type written;
    double seconds = 0.0;
  };
  std::map<routes::JobId, Estimate> estimates_;
  std::map<std::string, std::unique_ptr<MachineRunner>, std::less<>> runners_;
};

// The calibrated profile `name` from `calibration_db` (read-only), or the built-in defaults
// when the path is empty.
Result<pipeline::CalibratedProfile> LoadProfile(const std::string& calibration_db,
                                                const std::string& name);

}  // namespace fdm::fdmd
