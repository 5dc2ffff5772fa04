// DaemonClient: fdmctl's connection to fdmd's API on its Unix socket, and the one place where the
// API's answers become Status codes and exit codes, so every command that talks to fdmd reports
// a failure the same way:
//
//   HTTP 400 bad_stl, unreadable_part, unknown_part  DataError   exit 65 (the part's data)
//   HTTP 400 bad_request, unknown_machine           InvalidArgument  exit 64 (a flag's value)
//   HTTP 404                                        NotFound    exit 66 (no such job or machine)
//   HTTP 409                                        FailedPrecondition  exit 1 (not in this state)
//   HTTP 413                                        OutOfRange  exit 65 (the parts are too large)
//   HTTP 503, fdmd not running, a lost connection   Unavailable exit 69 (EX_UNAVAILABLE)
//   permission denied on the socket                 exit 77 (EX_NOPERM)
//   anything else (500, an answer that is not JSON) Internal    exit 1
//
// A 409 exits 1, not 75 (EX_TEMPFAIL): the conflict is the job's state (a done job cannot be
// resumed), which trying again does not change. Messages are the server's, followed by the
// status and the API's code: "no job 12 (404 not_found)".
//
// Thread-safety: a DaemonClient is used by one thread at a time; OpenStream clients are
// independent of it and may run on other threads.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "args.h"
#include "fdm/api/api_client.h"
#include "fdm/common/result.h"

namespace fdm::cli {

inline constexpr int kExitUnavailable = 69;   // fdmd is not running, or answered 503
inline constexpr int kExitNoPermission = 77;  // the user may not open fdmd's socket
inline constexpr char kDefaultSocket[] = "/run/fdmd/api.sock";
inline constexpr char kSocketEnv[] = "FDMD_SOCKET";

// The exit codes of the commands that talk to fdmd, for their --help.
extern const char kDaemonExitCodes[];

// --socket PATH (else $FDMD_SOCKET, else /run/fdmd/api.sock) and --json: every daemon command
// takes both; RunDaemonCommand appends them to the command's own flags.
std::vector<FlagSpec> DaemonFlags();

// The Status an HTTP error answer stands for (the table above). REQUIRES: r.status >= 300.
Status StatusOfAnswer(const api::ClientResponse& r);

class DaemonClient {
 public:
  // `source` says where the path came from, for messages ("--socket", "$FDMD_SOCKET").
  DaemonClient(std::string socket_path, std::string source);

  // Sends the request and returns the answer's JSON (null for 204); an HTTP error or a transport
  // failure is the Status of the table above.
  Result<nlohmann::json> Call(std::string_view method, std::string_view target,
                              const std::optional<nlohmann::json>& body = std::nullopt);
  Result<nlohmann::json> Get(std::string_view target) { return Call("GET", target); }
  // POSTs `bytes` as model/stl.
  Result<nlohmann::json> Upload(std::string_view target, std::string_view bytes);

  // A client of its own for an event stream (ApiClient::Stream), to run on another thread.
  api::ApiClient OpenStream() const;

  const std::string& socket_path() const { return socket_path_; }
  // True once a request failed because the socket may not be opened.
  bool permission_denied() const { return permission_denied_; }
  // The exit code of a command that failed with `status` through this client.
  int ExitCodeOf(const Status& status) const;

 private:
  Result<nlohmann::json> Answer(Result<api::ClientResponse> response, std::string_view method,
                                std::string_view target);

  std::string socket_path_;
  std::string source_;
  api::ApiClient client_;
  bool permission_denied_ = false;
};

// Runs a daemon command: parses `argv` against `flags` plus DaemonFlags(), prints --help (with
// kDaemonExitCodes after the flags), opens the client, and runs `body`, which returns the exit
// code itself or the Status of its failure (printed as "COMMAND: message").
using DaemonBody = std::function<Result<int>(const Args& args, DaemonClient& client)>;
int RunDaemonCommand(std::string_view command, const std::vector<std::string>& argv,
                     std::vector<FlagSpec> flags, std::string_view help, const DaemonBody& body);

// Prints `value` as the API gave it: indented, or on one line when `one_line` (a stream of
// documents, one per line). Ill-formed UTF-8 becomes U+FFFD.
void PrintJson(const nlohmann::json& value, bool one_line = false);

// Members of an answer, read without throwing: the value when `key` holds that type, else
// `fallback`.
std::string StringOf(const nlohmann::json& object, std::string_view key,
                     std::string_view fallback = "");
int64_t IntOf(const nlohmann::json& object, std::string_view key, int64_t fallback = 0);
double NumberOf(const nlohmann::json& object, std::string_view key, double fallback = 0.0);
// The member when it is there and not null.
const nlohmann::json* MemberOf(const nlohmann::json& object, std::string_view key);

// Who asks, for the "actor" of the changes a command makes (the job's events show it): the login
// name of the user running fdmctl, else "uid N".
std::string Actor();

// A job id from the command line: a positive decimal integer. InvalidArgument otherwise.
Result<int64_t> ParseJobId(std::string_view text);

}  // namespace fdm::cli
