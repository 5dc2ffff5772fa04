#include "daemon_client.h"

#include <fmt/format.h>

#include <pwd.h>
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <utility>

namespace fdm::cli {
namespace {

using nlohmann::json;

// The API's error codes that are about the data of a part rather than a flag.
bool IsPartDataCode(std::string_view code) {
  return code == "bad_stl" || code == "unreadable_part" || code == "unknown_part";
}

}  // namespace

const char kDaemonExitCodes[] =
    "\nExit codes: 0 done; 1 fdmd refused in the job's current state (HTTP 409) or failed;\n"
    "64 a flag or its value is wrong (HTTP 400); 65 a part's data is bad or too large (400\n"
    "bad_stl, 413); 66 no such job, machine or input file (HTTP 404); 69 fdmd is not running,\n"
    "not answering or unavailable (503); 77 the socket may not be opened (permission);\n"
    "130 stopped by Ctrl-C (a followed job goes on).\n";

std::vector<FlagSpec> DaemonFlags() {
  return {
      {"socket", true, "fdmd's API socket", "PATH", kDefaultSocket, false, kSocketEnv},
      {"json", false, "print the API's JSON instead of text", ""},
  };
}

Status StatusOfAnswer(const api::ClientResponse& r) {
  std::string code = "error";
  std::string message;
  if (Result<json> body = r.Json(); body && body->is_object()) {
    if (const json* e = MemberOf(*body, "error"); e && e->is_object()) {
      code = StringOf(*e, "code", code);
      message = StringOf(*e, "message");
    }
  }
  if (message.empty()) message = fmt::format("fdmd answered HTTP {}", r.status);
  std::string text = fmt::format("{} ({} {})", message, r.status, code);
  switch (r.status) {
    case 400:
      return IsPartDataCode(code) ? Status::DataError(std::move(text))
                                  : Status::InvalidArgument(std::move(text));
    case 404:
      return Status::NotFound(std::move(text));
    case 409:
      return Status::FailedPrecondition(std::move(text));
    case 413:
      return Status::OutOfRange(std::move(text));
    case 503:
      return Status::Unavailable(std::move(text));
    default:
      return Status::Internal(std::move(text));
  }
}

DaemonClient::DaemonClient(std::string socket_path, std::string source)
    : socket_path_(std::move(socket_path)),
      source_(std::move(source)),
      client_(api::ApiClient::Unix(socket_path_)) {}

Result<json> DaemonClient::Answer(Result<api::ClientResponse> response, std::string_view method,
                                  std::string_view target) {
  if (!response) {
    const Status& e = response.error();
    // ApiClient's only FailedPrecondition is a socket the user may not open.
    if (e.code() == StatusCode::kFailedPrecondition) permission_denied_ = true;
    if (e.message().rfind("fdmd is not running", 0) == 0) {
      return Status::Unavailable(
          fmt::format("{} (the path from {}): start fdmd (systemctl start fdmd), or name the "
                      "socket it serves with --socket PATH or ${}",
                      e.message(), source_, kSocketEnv));
    }
    return e;
  }
  if (response->status >= 300) return StatusOfAnswer(*response);
  if (response->status == 204 || response->body.empty()) return json();
  Result<json> body = response->Json();
  if (!body) {
    return Status::Internal(fmt::format("fdmd's answer to {} {} is not JSON: {}", method, target,
                                        body.error().message()));
  }
  return std::move(*body);
}

Result<json> DaemonClient::Call(std::string_view method, std::string_view target,
                                const std::optional<json>& body) {
  return Answer(client_.Request(method, target, body), method, target);
}

Result<json> DaemonClient::Upload(std::string_view target, std::string_view bytes) {
  return Answer(client_.RequestBytes("POST", target, bytes, "model/stl"), "POST", target);
}

api::ApiClient DaemonClient::OpenStream() const { return api::ApiClient::Unix(socket_path_); }

int DaemonClient::ExitCodeOf(const Status& status) const {
  if (permission_denied_) return kExitNoPermission;
  if (status.code() == StatusCode::kUnavailable) return kExitUnavailable;
  return ExitCodeFor(status);
}

int RunDaemonCommand(std::string_view command, const std::vector<std::string>& argv,
                     std::vector<FlagSpec> flags, std::string_view help, const DaemonBody& body) {
  for (FlagSpec& f : DaemonFlags()) flags.push_back(std::move(f));
  Args args;
  if (std::optional<int> exit = ParseOrExit(command, argv, flags, help, args)) {
    if (*exit == kExitOk) std::fputs(kDaemonExitCodes, stdout);  // after --help's flags
    return *exit;
  }
  DaemonClient client(args.Get("socket").value_or(kDefaultSocket), args.Source("socket"));
  Result<int> exit = kExitOk;
  try {
    exit = body(args, client);
  } catch (const json::exception& e) {
    // The accessors below do not throw; this is an answer of a shape no command expects.
    exit = Status::Internal(fmt::format("an answer of fdmd has an unexpected shape: {}", e.what()));
  }
  std::fflush(stdout);
  if (exit) return *exit;
  fmt::print(stderr, "{}: {}\n", command, exit.error().message());
  return client.ExitCodeOf(exit.error());
}

void PrintJson(const json& value, bool one_line) {
  const std::string text =
      value.dump(one_line ? -1 : 2, ' ', false, json::error_handler_t::replace);
  std::fwrite(text.data(), 1, text.size(), stdout);
  std::fputc('\n', stdout);
  if (one_line) std::fflush(stdout);
}

const json* MemberOf(const json& object, std::string_view key) {
  if (!object.is_object()) return nullptr;
  auto it = object.find(key);
  if (it == object.end() || it->is_null()) return nullptr;
  return &*it;
}

std::string StringOf(const json& object, std::string_view key, std::string_view fallback) {
  const json* v = MemberOf(object, key);
  return v && v->is_string() ? v->get<std::string>() : std::string(fallback);
}

int64_t IntOf(const json& object, std::string_view key, int64_t fallback) {
  const json* v = MemberOf(object, key);
  if (v && v->is_number_integer()) return v->get<int64_t>();
  if (v && v->is_number_unsigned()) return static_cast<int64_t>(v->get<uint64_t>());
  return fallback;
}

double NumberOf(const json& object, std::string_view key, double fallback) {
  const json* v = MemberOf(object, key);
  return v && v->is_number() ? v->get<double>() : fallback;
}

std::string Actor() {
  const uid_t uid = ::getuid();
  std::vector<char> buffer(4096);
  struct passwd entry {};
  struct passwd* found = nullptr;
  if (::getpwuid_r(uid, &entry, buffer.data(), buffer.size(), &found) == 0 && found &&
      found->pw_name) {
    // The API takes 1 to 64 bytes without control characters; login names are printable ASCII.
    const std::string_view name = found->pw_name;
    if (!name.empty() && name.size() <= 64 &&
        std::all_of(name.begin(), name.end(), [](char c) { return c > 0x20 && c < 0x7f; })) {
      return std::string(name);
    }
  }
  return fmt::format("uid {}", uid);
}

Result<int64_t> ParseJobId(std::string_view text) {
  int64_t id = 0;
  const char* end = text.data() + text.size();
  auto [ptr, ec] = std::from_chars(text.data(), end, id);
  if (text.empty() || text[0] == '+' || ec != std::errc() || ptr != end || id <= 0) {
    return Status::InvalidArgument(
        fmt::format("'{}' is not a job id (a positive whole number, as fdmctl jobs lists)", text));
  }
  return id;
}

}  // namespace fdm::cli
