// How a caller follows and stops a long job: a progress callback (stage, fraction done), a
// warning callback (each warning as it is found), and a cancellation token another thread may
// set. The pipeline checks the token between layers and
// between stages; a cancelled job returns Status Cancelled naming where it stopped, and writes
// nothing.
//
// Thread-safety: CancelToken::Cancel and cancelled() may be called from any thread. The progress
// and warning callbacks are called on the thread that runs the job, never from a worker.
#pragma once

#include <atomic>
#include <functional>
#include <string_view>

namespace fdm::pipeline {

class CancelToken {
 public:
  void Cancel() { cancelled_.store(true, std::memory_order_relaxed); }
  bool cancelled() const { return cancelled_.load(std::memory_order_relaxed); }

 private:
  std::atomic<bool> cancelled_{false};
};

// `stage` is one of "load", "slice", "roads", "program", "gcode", "write", followed by the
// method for the per-method stages ("roads local"); `fraction` runs from 0 to 1 within a stage.
using ProgressFn = std::function<void(std::string_view stage, double fraction)>;
// A warning such as a part that is not watertight; the job goes on.
using WarningFn = std::function<void(std::string_view warning)>;

struct RunControl {
  ProgressFn progress;                  // may be empty
  WarningFn warning;                    // may be empty; warnings are also in the job's result
  const CancelToken* cancel = nullptr;  // may be null: not cancellable

  bool cancelled() const { return cancel && cancel->cancelled(); }
  void Report(std::string_view stage, double fraction) const {
    if (progress) progress(stage, fraction);
  }
  void Warn(std::string_view text) const {
    if (warning) warning(text);
  }
};

}  // namespace fdm::pipeline
