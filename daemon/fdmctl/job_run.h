// Running a pipeline job from a command the way plan and slice do: a progress line on stderr once
// the job has run for a second (rewritten in place on a terminal, one line per finished stage
// otherwise), warnings printed as they are found, and Ctrl-C (SIGINT) cancelling the job, which
// then returns Cancelled (exit 130) with nothing written.
//
// Thread-safety: one JobRun at a time in a process (it owns the SIGINT handler while it lives);
// its RunControl is for the job it is passed to.
#pragma once

#include <chrono>
#include <string>
#include <string_view>

#include "fdm/pipeline/run_control.h"

namespace fdm::cli {

class JobRun {
 public:
  // `command` starts every line ("fdmctl slice"); `quiet`: no progress line (warnings still go
  // to stderr). Installs the SIGINT handler; the destructor puts the previous one back.
  JobRun(std::string command, bool quiet);
  ~JobRun();
  JobRun(const JobRun&) = delete;
  JobRun& operator=(const JobRun&) = delete;

  // Progress and warnings to stderr, cancelled by SIGINT.
  const pipeline::RunControl& control() const { return control_; }

  // Clears the progress line, for what is printed next.
  void Done();

 private:
  void Progress(std::string_view stage, double fraction);
  void Warn(std::string_view text);

  std::string command_;
  bool quiet_;
  bool tty_;
  bool shown_ = false;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  std::string stage_;
  int pct_ = -1;
  pipeline::CancelToken cancel_;
  pipeline::RunControl control_;
  void (*previous_)(int) = nullptr;
};

}  // namespace fdm::cli
