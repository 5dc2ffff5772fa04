// fdm-sim serve: the simulated machine on a pty, speaking the real link protocol, until SIGINT
// or SIGTERM; then the build report (docs/SIMULATOR.md, "Serving a link").
#include <signal.h>

#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "args.h"
#include "commands.h"
#include "fdm/common/atomic_file.h"
#include "fdm/sim/serve.h"
#include "model_flags.h"

namespace fdm::sim::tools {
namespace {

using cli::FlagSpec;

std::string DefaultsNote(std::string_view text) { return fmt::format("(default {})", text); }

std::string Millis(hwlink::Duration d) {
  return fmt::format("{}ms", std::chrono::duration_cast<std::chrono::milliseconds>(d).count());
}

std::vector<FlagSpec> Flags() {
  const LinkSettings d;
  return {
      {"link", true, "make a symlink PATH to the pty (kept pointing at it, removed on exit)",
       "PATH"},
      {"control", true, "a Unix socket PATH taking JSON control requests, one per line", "PATH"},
      {"report", true, "write the build report (JSON) to FILE on exit, whole or not at all",
       "FILE"},
      {"report-text", false, "on exit, also print the build report as text on stdout", ""},
      {"machine-id", true, "the id HELLO_REPLY reports " + DefaultsNote(d.machine.machine_id),
       "ID"},
      {"baud", true,
       fmt::format("line rate the pty is paced to, 10 bits a byte, {} to {} {}", kMinBaud, kMaxBaud,
                   DefaultsNote(std::to_string(d.baud))),
       "BITS_PER_S"},
      {"queue-commands", true,
       fmt::format("command queue capacity, 1 to {} {}", kMaxQueueCommands,
                   DefaultsNote(std::to_string(d.machine.capacity))),
       "N"},
      {"receive-buffer-bytes", true,
       fmt::format("largest DATA payload of several commands the machine takes, {} to {} {}",
                   kMinReceiveBufferBytes, hwlink::kMaxPayload,
                   DefaultsNote(std::to_string(d.machine.max_payload))),
       "N"},
      {"link-timeout", true,
       "host silence after which the machine reports the link lost " +
           DefaultsNote(Millis(d.machine.link_timeout)),
       "DURATION"},
      {"speed", true,
       "simulated seconds per wall second, or 'max' to run as fast as possible " +
           DefaultsNote(d.max_speed() ? "max" : fmt::format("{}", d.speed)),
       "FACTOR"},
      {"underrun-after", true,
       "at --speed max, how long the queue must stay empty while building to count as an "
       "underrun " +
           DefaultsNote(Millis(d.underrun_after)),
       "DURATION"},
      {"bit-error-rate", true,
       fmt::format("bits flipped per bit on the line, 0 to {} (default {})", kMaxBitErrorRate,
                   d.noise.bit_error_rate),
       "RATE"},
      {"drop-rate", true,
       fmt::format("bytes dropped per byte on the line, 0 to {} (default {})", kMaxDropRate,
                   d.noise.drop_rate),
       "RATE"},
      {"noise-direction", true,
       "where the noise applies: both, to-machine, to-host " +
           DefaultsNote(LineDirectionName(d.noise.direction)),
       "DIR"},
      {"fault", true,
       "a fault KIND@WHEN[+DURATION], repeatable: KIND disconnect, mute, stall, power-loss, "
       "filament-out, heater-liquefier, heater-chamber; WHEN a wall time since start (2s) or "
       "bytes through the link (4000bytes)",
       "SPEC"},
      {"seed", true, "seed of the noise's random streams " + DefaultsNote(std::to_string(d.seed)),
       "N"},
      {"plate-sensor", false,
       "report the plate occupied from the first road laid until the 'plate-clear' control "
       "request (the part taken off); without it the plate is reported unknown",
       ""},
      {"road-gauge", false, "measure every road laid and report its width to the host", ""},
  };
}

constexpr const char* kHelp =
    "Usage: fdm-sim serve [--link PATH] [--control PATH] [--report FILE] [OPTIONS]\n"
    "\n"
    "Serves a simulated FDM 1600 on a new pseudo-terminal, speaking the machine link protocol\n"
    "(docs/PROTOCOL.md) with the project's MachineSession: a host opens the pty's path (printed\n"
    "on the first line of output) or the --link symlink. Commands execute in simulated time:\n"
    "in real time, --speed N times faster, or as fast as possible. Faults are injected by flag\n"
    "and through the --control socket (docs/SIMULATOR.md, \"Serving a link\"). Runs until\n"
    "SIGINT, SIGTERM or SIGHUP, then writes the build report (to --report, else to stdout)\n"
    "and removes the symlink and the socket. --config FILE's `link` object sets what the\n"
    "link flags set; flags win over it.\n"
    "Exit codes: 0 stopped by a signal, 64 a wrong flag or value (or a file that is not a\n"
    "symlink or socket in the way of --link or --control), 65 a bad config file, 66 a config\n"
    "file that cannot be read, 74 the report could not be written, 1 the pty or the socket\n"
    "could not be made.\n"
    "\n";

// Applies the link flags given to `s` (after the config file's values).
Status ApplyFlags(const cli::Args& args, LinkSettings& s) {
  const auto where = [](const std::string& flag) { return ValueSource{"--" + flag, true}; };
  if (auto v = args.Get("machine-id"); v && args.Has("machine-id")) {
    FDM_RETURN_IF_ERROR(CheckMachineId(where("machine-id"), *v));
    s.machine.machine_id = *v;
  }
  if (args.Has("baud")) {
    FDM_ASSIGN_OR_RETURN(uint64_t baud,
                         ParseCountValue(where("baud"), *args.Get("baud"), kMinBaud, kMaxBaud));
    s.baud = static_cast<uint32_t>(baud);
  }
  if (args.Has("queue-commands")) {
    FDM_ASSIGN_OR_RETURN(uint64_t q,
                         ParseCountValue(where("queue-commands"), *args.Get("queue-commands"), 1,
                                         kMaxQueueCommands));
    s.machine.capacity = static_cast<uint16_t>(q);
  }
  if (args.Has("receive-buffer-bytes")) {
    FDM_ASSIGN_OR_RETURN(uint64_t b, ParseCountValue(where("receive-buffer-bytes"),
                                                     *args.Get("receive-buffer-bytes"),
                                                     kMinReceiveBufferBytes, hwlink::kMaxPayload));
    s.machine.max_payload = static_cast<uint8_t>(b);
  }
  if (args.Has("link-timeout")) {
    FDM_ASSIGN_OR_RETURN(s.machine.link_timeout,
                         ParseDurationValue(where("link-timeout"), *args.Get("link-timeout")));
    if (s.machine.link_timeout <= hwlink::Duration{0}) {
      return where("link-timeout").Error("must be positive");
    }
  }
  if (args.Has("speed")) {
    FDM_ASSIGN_OR_RETURN(s.speed, ParseSpeedValue(where("speed"), *args.Get("speed")));
  }
  if (args.Has("underrun-after")) {
    FDM_ASSIGN_OR_RETURN(s.underrun_after,
                         ParseDurationValue(where("underrun-after"), *args.Get("underrun-after")));
  }
  if (args.Has("bit-error-rate")) {
    FDM_ASSIGN_OR_RETURN(
        s.noise.bit_error_rate,
        ParseRateValue(where("bit-error-rate"), *args.Get("bit-error-rate"), kMaxBitErrorRate));
  }
  if (args.Has("drop-rate")) {
    FDM_ASSIGN_OR_RETURN(s.noise.drop_rate,
                         ParseRateValue(where("drop-rate"), *args.Get("drop-rate"), kMaxDropRate));
  }
  if (args.Has("noise-direction")) {
    FDM_ASSIGN_OR_RETURN(s.noise.direction, ParseDirectionValue(where("noise-direction"),
                                                                *args.Get("noise-direction")));
  }
  if (args.Has("seed")) {
    FDM_ASSIGN_OR_RETURN(s.seed, ParseCountValue(where("seed"), *args.Get("seed"), 0,
                                                 std::numeric_limits<uint64_t>::max()));
  }
  if (args.Has("plate-sensor")) s.plate_sensor = true;
  if (args.Has("road-gauge")) s.road_gauge = true;
  const std::vector<std::string> faults = args.GetAll("fault");
  if (s.faults.size() + faults.size() > kMaxFaults) {
    return where("fault").Error(fmt::format("at most {} faults", kMaxFaults));
  }
  for (const std::string& f : faults) {
    FDM_ASSIGN_OR_RETURN(FaultSpec spec, ParseFaultFlag("--fault", f));
    s.faults.push_back(spec);
  }
  return Status::Ok();
}

// The machine model from --config and --set, the link from the config file's `link` object.
Status LoadServeConfig(const cli::Args& args, ServeOptions& options) {
  FDM_ASSIGN_OR_RETURN(SimConfig config, ConfigFromFlags(args));
  options.model = config.model;
  if (config.link_json.empty()) return Status::Ok();
  return ApplyLinkJson(config.link_json, args.Get("config").value_or("the config file"),
                       options.link);
}

int Fail(const Status& s) {
  fmt::print(stderr, "fdm-sim serve: {}\n", s.message());
  return cli::ExitCodeFor(s);
}

}  // namespace

int RunServe(const std::vector<std::string>& argv) {
  std::vector<FlagSpec> flags = Flags();
  for (FlagSpec& f : ModelFlags()) flags.push_back(std::move(f));
  cli::Args args;
  if (auto exit = cli::ParseOrExit("fdm-sim serve", argv, flags, kHelp, args)) return *exit;
  if (!args.positional().empty()) {
    return Fail(Status::InvalidArgument(
        fmt::format("takes no arguments, found '{}'", args.positional().front())));
  }
  ServeOptions options;
  if (Status loaded = LoadServeConfig(args, options); !loaded.ok()) return Fail(loaded);
  if (Status s = ApplyFlags(args, options.link); !s.ok()) return Fail(s);
  options.link_path = args.Get("link").value_or("");
  options.control_path = args.Get("control").value_or("");

  // Signals are taken by sigwait on this thread: blocked before any thread starts, so every
  // thread inherits the mask and none is interrupted.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  sigaddset(&stop_signals, SIGHUP);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);

  Result<std::unique_ptr<Server>> server = Server::Start(options);
  if (!server) return Fail(server.error());
  const LinkSettings& l = options.link;
  fmt::print("fdm-sim serve: {} on {}{}{}, {} baud, speed {}\n", l.machine.machine_id,
             (*server)->slave_path(),
             options.link_path.empty() ? "" : " (link " + options.link_path + ")",
             options.control_path.empty() ? "" : ", control " + options.control_path, l.baud,
             l.max_speed() ? std::string("max") : fmt::format("{}", l.speed));
  std::fflush(stdout);

  int signal = 0;
  sigwait(&stop_signals, &signal);
  (*server)->Stop();
  const BuildReport report = (*server)->FinalReport();
  server->reset();  // removes the symlink
  const std::string json = BuildReportJson(report);
  fmt::print(stderr,
             "fdm-sim serve: stopped by {}: {} commands executed (last index {}), {:.3f} "
             "simulated s\n",
             signal == SIGINT    ? "SIGINT"
             : signal == SIGTERM ? "SIGTERM"
                                 : "SIGHUP",
             report.commands_executed, report.last_executed_index, report.total_time_s);
  if (args.Has("report")) {
    Status written = WriteFileAtomically(*args.Get("report"), json);
    if (!written.ok()) return Fail(written);
  } else if (!args.Has("report-text")) {
    fmt::print("{}\n", json);
  }
  if (args.Has("report-text")) fmt::print("{}", BuildReportText(report));
  return cli::kExitOk;
}

}  // namespace fdm::sim::tools
