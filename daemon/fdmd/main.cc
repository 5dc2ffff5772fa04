// fdmd: the machine-control daemon. `fdmd --check` reads the configuration and names every
// mistake in it; `fdmd` serves: the API (serve.h) over the job store, the slicing worker and one
// runner per machine (daemon.h).
#include <string>
#include <string_view>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "fdm/daemon/config.h"
#include "serve.h"

namespace {

constexpr int kExitOk = 0;
constexpr int kExitUsage = 64;    // EX_USAGE: a flag or its value is wrong
constexpr int kExitNoInput = 66;  // EX_NOINPUT: the configuration file cannot be read
constexpr int kExitConfig = 78;   // EX_CONFIG: the configuration has mistakes
constexpr std::string_view kDefaultConfig = "/etc/fdmd/fdmd.conf";

constexpr std::string_view kUsage = R"(usage: fdmd [--config FILE]
       fdmd --check [--config FILE]
       fdmd --help | --version

fdmd drives FDM machines and runs their job queue: it serves its API (docs/API.md) on the
configured Unix socket, slices submitted jobs, and streams each ready job to its machine over
the serial link, recording every state change and a checkpoint per z step in the job store.
fdmctl is its client.

  --config FILE    the configuration file (default /etc/fdmd/fdmd.conf); docs/CONFIG.md
                   describes every key
  --check          read the configuration, its token file and every machine's calibration
                   profile, list every mistake (file, line, key) or print a summary, and exit
  --help           this text
  --version        the version

signals: SIGTERM and SIGINT pause every build at its next safe point (the end of a z step),
record its checkpoint and stop; SIGHUP reloads the configuration: the queue policy takes
effect at once, changes to the machines, the API and the state directory at the next start,
and a file with mistakes is reported and the running configuration kept

exit status: 0 stopped cleanly (or the configuration is good), 64 wrong usage, 66 the
configuration file cannot be read, 78 the configuration has mistakes (each is listed on
stderr), 69 the API socket or a state file cannot be used, 1 another failure
)";

std::string Ms(std::chrono::milliseconds d) { return fmt::format("{} ms", d.count()); }

void PrintSummary(const fdm::daemon::Config& c) {
  fmt::print("{}: ok\n", c.file);
  fmt::print("state directory   {}\n", c.state_directory);
  fmt::print("calibration       {}\n",
             c.calibration_db.empty() ? "the built-in defaults" : c.calibration_db);
  fmt::print("api socket        {}\n", c.api.socket);
  if (c.api.tcp_port) {
    fmt::print("api tcp           loopback port {}, bearer token in {}\n", *c.api.tcp_port,
               c.api.token_file);
  } else {
    fmt::print("api tcp           off\n");
  }
  const auto& q = c.queue;
  fmt::print("queue             plate-clear confirmation {}{}; ",
             q.require_plate_clear ? "required between jobs" : "not required",
             q.plate_sensor_confirms_clear ? " (a machine's plate sensor confirms it too)"
                                           : " (from the operator only)");
  if (q.default_not_before) {
    fmt::print("default start not before {:02}:{:02} local; ", q.default_not_before->count() / 60,
               q.default_not_before->count() % 60);
  } else {
    fmt::print("jobs may start at once; ");
  }
  fmt::print("parts up to {} MiB per job\n", q.max_parts_bytes >> 20);
  fmt::print("machines          {}\n", c.machines.size());
  for (const auto& m : c.machines) {
    fmt::print("  {}: {} at {} baud, profile {}, envelope {} x {} x {} mm\n", m.name, m.device,
               m.baud, m.profile, m.envelope_mm[0], m.envelope_mm[1], m.envelope_mm[2]);
    fmt::print(
        "    link: {} frames in flight, heartbeat {}, lost after {}, first retransmit after {}, "
        "reconnect at most every {}\n",
        m.link.window_frames, Ms(m.link.heartbeat), Ms(m.link.link_timeout),
        Ms(m.link.retransmit_initial), Ms(m.link.reconnect_max));
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string_view> args(argv + 1, argv + argc);
  bool check = false;
  std::string config(kDefaultConfig);
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string_view a = args[i];
    if (a == "--help" || a == "-h") {
      fmt::print("{}", kUsage);
      return kExitOk;
    }
    if (a == "--version") {
      fmt::print("fdmd {}\n", FDM_VERSION);
      return kExitOk;
    }
    if (a == "--check") {
      check = true;
    } else if (a == "--config") {
      if (i + 1 == args.size()) {
        fmt::print(stderr, "fdmd: --config needs a file\n");
        return kExitUsage;
      }
      config = std::string(args[++i]);
    } else if (a.starts_with("--config=")) {
      config = std::string(a.substr(9));
    } else {
      fmt::print(stderr, "fdmd: unknown argument '{}'\n\n{}", a, kUsage);
      return kExitUsage;
    }
  }
  if (config.empty()) {
    fmt::print(stderr, "fdmd: --config needs a file\n");
    return kExitUsage;
  }
  fdm::Result<fdm::daemon::Config> loaded = fdm::daemon::LoadConfig(config);
  if (!loaded) {
    fmt::print(stderr, "{}\n", loaded.error().message());
    if (loaded.error().code() == fdm::StatusCode::kNotFound) return kExitNoInput;
    return kExitConfig;
  }
  if (!check) return fdm::fdmd::Serve(*loaded);
  int status = kExitOk;
  if (fdm::Status s = fdm::fdmd::CheckBeyondTheFile(*loaded); !s.ok()) {
    fmt::print(stderr, "{}\n", s.message());
    status = kExitConfig;
  }
  PrintSummary(*loaded);
  return status;
}
