// Serve: fdmd's serving mode. Starts the daemon's work (daemon.h), opens its own connection to
// the job store for the API's routes, serves the API on the configured socket (and TCP with its
// token) on one I/O thread, tells systemd when it is ready and while it makes progress, and
// stops cleanly on SIGTERM or SIGINT: builds pause at their next safe point, their checkpoints
// are recorded, the socket is removed.
//
// Thread-safety: called once, from main.
#pragma once

#include "fdm/common/status.h"
#include "fdm/daemon/config.h"

namespace fdm::fdmd {

// Serves until a stop signal; returns the process's exit status.
int Serve(const daemon::Config& config);

// What `fdmd --check` checks beyond the file: the token file is readable and long enough, and
// every machine's profile is in the calibration database with an active fit. One message per
// problem, one per line.
Status CheckBeyondTheFile(const daemon::Config& config);

}  // namespace fdm::fdmd
