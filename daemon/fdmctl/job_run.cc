#include "job_run.h"

#include <fmt/format.h>
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdio>

namespace fdm::cli {
namespace {

std::atomic<pipeline::CancelToken*> g_cancel{nullptr};

extern "C" void OnInterrupt(int) {
  if (pipeline::CancelToken* t = g_cancel.load()) t->Cancel();
}

}  // namespace

JobRun::JobRun(std::string command, bool quiet)
    : command_(std::move(command)), quiet_(quiet), tty_(::isatty(2) == 1) {
  control_.cancel = &cancel_;
  control_.progress = [this](std::string_view stage, double f) { Progress(stage, f); };
  control_.warning = [this](std::string_view text) { Warn(text); };
  g_cancel.store(&cancel_);
  previous_ = std::signal(SIGINT, OnInterrupt);
}

JobRun::~JobRun() {
  Done();
  std::signal(SIGINT, previous_ == SIG_ERR ? SIG_DFL : previous_);
  g_cancel.store(nullptr);
}

void JobRun::Progress(std::string_view stage, double fraction) {
  if (quiet_) return;
  if (std::chrono::steady_clock::now() - start_ < std::chrono::seconds(1)) return;
  const int pct = static_cast<int>(fraction * 100);
  if (tty_) {
    if (stage == stage_ && pct == pct_) return;
    fmt::print(stderr, "\r{}: {:<20} {:>3}%", command_, stage, pct);
    shown_ = true;
  } else if (fraction >= 1.0) {
    fmt::print(stderr, "{}: {} done\n", command_, stage);
  }
  stage_ = stage;
  pct_ = pct;
}

void JobRun::Warn(std::string_view text) {
  Done();
  pct_ = -1;  // the progress line is drawn again at the next report
  fmt::print(stderr, "{}: warning: {}\n", command_, text);
}

void JobRun::Done() {
  if (shown_) fmt::print(stderr, "\r{:60}\r", "");
  shown_ = false;
}

}  // namespace fdm::cli
