// SlicingWorker: the thread that turns queued jobs into machine programs. It takes the queued
// job with the highest priority (then the oldest), marks it slicing, runs the pipeline on its
// stored parts with its machine's envelope and calibrated profile, writes the program to the
// state directory (state_paths.h) and marks the job ready, or failed with the pipeline's message
// (a part outside the envelope, parts placed into each other, a road width no curve covers).
//
// A job cancelled while slicing stops between layers and becomes cancelled; when the worker is
// stopped, the job it was slicing goes back to queued and is sliced again at the next start.
// Nothing is written for a job that did not become ready.
//
// Thread-safety: Wake, Cancel and Stop may be called from any thread.
#pragma once

#include <condition_variable>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "fdm/daemon/config.h"
#include "fdm/jobstore/job_store.h"
#include "fdm/pipeline/calibdb_profile.h"
#include "fdm/pipeline/run_control.h"
#include "job_events.h"

namespace fdm::fdmd {

struct SlicingOptions {
  const daemon::Config* config = nullptr;  // REQUIRES: outlives the worker
  // The calibrated profile of each profile name the machines use. REQUIRES: outlive the worker.
  std::map<std::string, const pipeline::CalibratedProfile*, std::less<>> profiles;
  JobEvents* events = nullptr;  // REQUIRES: not null, outlives the worker
  jobstore::JobStoreOptions store;
  int threads = 0;  // the pipeline's road workers; 0: its default
  // Called on the worker's thread when a job became ready.
  std::function<void(jobstore::JobId)> on_ready;
};

class SlicingWorker {
 public:
  // Opens the worker's own connection to the job store and starts its thread.
  static Result<std::unique_ptr<SlicingWorker>> Start(SlicingOptions options);
  ~SlicingWorker();  // Stop()
  SlicingWorker(const SlicingWorker&) = delete;
  SlicingWorker& operator=(const SlicingWorker&) = delete;

  // A job may have been queued.
  void Wake();
  // True when `id` is the job being sliced; it then stops between layers and becomes cancelled.
  bool Cancel(jobstore::JobId id);
  // Stops the thread; a job being sliced goes back to queued. Idempotent.
  void Stop();

 private:
  SlicingWorker(SlicingOptions options, jobstore::JobStore store);
  void Run();
  void SliceOne(const jobstore::JobRecord& job);
  Status Slice(const jobstore::JobRecord& job, const pipeline::CancelToken& cancel,
               std::string& summary);

  SlicingOptions options_;
  jobstore::JobStore store_;
  std::mutex mu_;
  std::condition_variable cv_;
  bool stop_ = false;
  bool woken_ = false;
  std::optional<jobstore::JobId> current_;
  bool cancel_current_ = false;
  pipeline::CancelToken* token_ = nullptr;  // the current job's, while it is sliced
  std::thread thread_;
};

}  // namespace fdm::fdmd
