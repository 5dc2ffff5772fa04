// DriveClient: what `fdmctl drive` and `fdmctl calib build` ask of fdmd for one machine, over its
// API socket: upload a machine program (POST /v1/programs), send one drive operation (POST
// /v1/machines/{name}/drive), and follow it (GET /v1/machines/{name}) until the machine has
// executed every command it queued.
//
// Following stops early, with an error that says what to do, when the machine reports a new
// fault (it holds its queue until the emergency stop clears it), when the runner stops a drive
// program before its end, when the link fails or the machine's session restarted (its indices
// went back: a power loss or reset), and on Ctrl-C, which only stops the waiting: the commands
// stay queued on the machine, and the message says so and how to stop them.
//
// fdmd's error answers become Statuses by meaning, so the exit code tells them apart: 400
// InvalidArgument (a value given was wrong; a damaged program is DataError), 404 NotFound, 409
// FailedPrecondition (busy with a job), 413 OutOfRange, 503 Unavailable; the message is fdmd's.
//
// Thread-safety: none; one thread uses a client. Wait owns SIGINT while it runs.
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "args.h"
#include "fdm/api/api_client.h"
#include "fdm/common/result.h"

namespace fdm::cli {

// --socket PATH: fdmd's API socket, else $FDMD_SOCKET, else /run/fdmd/api.sock.
FlagSpec SocketFlag();

// What fdmd queued for one drive operation: the machine's indices [first_index, end_index) and
// what it did, in words.
struct DriveQueued {
  uint64_t first_index = 0;
  uint64_t end_index = 0;
  std::string message;
  std::string last_error_before;  // the machine's last fault before it was sent
};

// What fdmd stored a program upload as.
struct UploadedProgram {
  std::string hash;
  uint64_t commands = 0;
  uint64_t z_steps = 0;
  double estimated_s = 0.0;
};

// A machine as GET /v1/machines/{name} shows it: what following a command needs.
// What fdmd made of a calibration block's measurements from the machine (API.md, "calibration"
// of a machine).
struct CalibrationView {
  int64_t run = 0;
  uint64_t end_index = 0;
  std::string state;  // building, collecting, recorded, none, failed
  size_t measurements = 0;
  std::optional<int64_t> first_id, last_id;
  std::string message;
};

struct MachineView {
  std::string link;
  std::string activity;
  std::string last_error;
  std::optional<int64_t> job;
  std::optional<uint64_t> exec_next;  // none before the runner has reported the machine
  std::optional<CalibrationView> calibration;
};

struct WaitOptions {
  // A drive program: the runner ends it early on a fault or a lost session, so following it ends
  // when the machine is no longer running it.
  bool program = false;
  std::chrono::milliseconds poll{100};
  std::chrono::milliseconds first_note{2000};  // a progress line once it has run this long
  std::chrono::milliseconds note_every{5000};  // and then this often
};

class DriveClient {
 public:
  DriveClient(std::string socket, std::string machine);

  const std::string& machine() const { return machine_; }

  // Uploads a program file's bytes. `label` (the file's name) starts an error's message.
  Result<UploadedProgram> UploadProgram(std::string_view bytes, std::string_view label);
  // Sends one drive operation (the endpoint's JSON body).
  Result<DriveQueued> Send(const nlohmann::json& operation);
  Result<MachineView> Machine();
  // Follows `queued` until the machine has executed it (see above). Progress lines go to stderr,
  // each starting with `command`. Cancelled on Ctrl-C.
  Status Wait(const DriveQueued& queued, const WaitOptions& options, std::string_view command);

 private:
  api::ApiClient client_;
  std::string machine_;
};

// Sends `operation` and, when `wait`, follows it; then prints on stdout what was done ("sim:
// homing: done in 0.4 s") or queued. `command` starts progress lines.
Result<DriveQueued> Perform(DriveClient& client, const nlohmann::json& operation, bool wait,
                            const WaitOptions& options, std::string_view command);

// The Status of fdmd's error answer `r` (see above).
Status StatusOf(const api::ClientResponse& r);

}  // namespace fdm::cli
