// FollowJobs: `fdmctl status --follow` and `fdmctl submit --follow`. Subscribes to fdmd's event
// stream (GET /v1/events) and shows each followed job until it ends (done, failed, cancelled,
// interrupted, deleted):
//
// - On a terminal, one line per job is redrawn in place: the progress bar with percent, z step,
//   commands, elapsed time and ETA with its finish-by clock time; or what the job waits for
//   ("waiting for the plate of sim to be confirmed clear: fdmctl plate-clear sim"). Each state
//   change is printed as a line above them, from the job store's own record (time, from -> to,
//   reason, actor), so none is lost or printed twice.
// - Otherwise (a log, a pipe), a plain line per change: state changes at once, progress at most
//   every `plain_interval`, and the latest progress before each state change.
// - With `json`, one JSON document per line: each event about a followed job as fdmd sent it,
//   {"event": TYPE, "id": ID, "data": DATA}, and last {"event": "end", "data": JOB} per job.
//
// The jobs are read again whenever an event concerns them and every `poll_interval` (which also
// tells what a ready job waits for, from its machine). With `new_jobs`, a job newer than every
// job followed so far that has not ended is followed too, from the moment its `job` event
// arrives or the next poll finds it (GET /v1/jobs of the unfinished states: so one submitted
// before the stream opened, or while fdmd was away, is not missed). When the stream drops (fdmd
// restarted), following says so, reconnects with back-off (0.5 s doubling to 5 s) and re-reads the
// jobs, printing the changes it missed; fdmd away for `give_up_after` ends following with 69.
// Ctrl-C stops following, never the jobs: it exits 130.
//
// Thread-safety: call from one thread; it installs a SIGINT handler while it runs. The event
// stream is read on a thread of its own.
#pragma once

#include <chrono>
#include <cstdint>
#include <vector>

#include "daemon_client.h"

namespace fdm::cli {

struct FollowOptions {
  bool json = false;
  bool terminal = false;  // redraw lines in place (stdout is a terminal)
  bool new_jobs = false;  // also follow the jobs submitted while following
  std::chrono::milliseconds plain_interval{5000};
  std::chrono::milliseconds poll_interval{2000};
  std::chrono::milliseconds give_up_after{300'000};
};

// The options for stdout: a terminal when it is one and TERM is not "dumb".
FollowOptions FollowOptionsForStdout(bool json);

// The ids of the `limit` newest jobs that have not ended, oldest first (GET /v1/jobs); `more`,
// when not null, is set when older unfinished jobs were left out.
Result<std::vector<int64_t>> UnfinishedJobIds(DaemonClient& client, int limit, bool* more);

// Follows `jobs` (REQUIRES: not empty), and with `new_jobs` the newer ones, until each has ended.
// Returns the exit code: 0 when every job is done, 1 when one ended otherwise (its reason printed),
// 130 after Ctrl-C, 69 when fdmd stayed away. Errors are those of the first read of a job (NotFound
// for an unknown one, Unavailable when fdmd is not running).
Result<int> FollowJobs(DaemonClient& client, const std::vector<int64_t>& jobs,
                       const FollowOptions& options);

}  // namespace fdm::cli
