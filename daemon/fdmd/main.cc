// fdmd: the machine-control daemon. Its one mode today is --check: read the configuration, name
// every mistake in it, and print what it configures. Serving (the API, the links, the queue)
// stands on the configuration and the job store and comes next.
#include <string>
#include <string_view>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "fdm/daemon/config.h"

namespace {

constexpr int kExitOk = 0;
constexpr int kExitUsage = 64;    // EX_USAGE: a flag or its value is wrong
constexpr int kExitNoInput = 66;  // EX_NOINPUT: the configuration file cannot be read
constexpr int kExitConfig = 78;   // EX_CONFIG: the configuration has mistakes
constexpr std::string_view kDefaultConfig = "/etc/fdmd/fdmd.conf";

constexpr std::string_view kUsage = R"(usage: fdmd --check [--config FILE]
       fdmd --help | --version

fdmd drives FDM machines and runs their job queue. This build checks its configuration only;
serving (the API, the machine links, the queue) is not part of it yet.

  --check          read the configuration, list every mistake (file, line, key) or print a
                   summary of what it configures
  --config FILE    the configuration file (default /etc/fdmd/fdmd.conf); docs/CONFIG.md
                   describes every key
  --help           this text
  --version        the version

exit status: 0 the configuration is good, 64 wrong usage, 66 the file cannot be read,
78 the configuration has mistakes (each is listed on stderr)
)";

std::string Ms(std::chrono::milliseconds d) { return fmt::format("{} ms", d.count()); }

void PrintSummary(const fdm::daemon::Config& c) {
  fmt::print("{}: ok\n", c.file);
  fmt::print("state directory   {}\n", c.state_directory);
  fmt::print("api socket        {}\n", c.api.socket);
  if (c.api.tcp_port) {
    fmt::print("api tcp           loopback port {}, bearer token in {}\n", *c.api.tcp_port,
               c.api.token_file);
  } else {
    fmt::print("api tcp           off\n");
  }
  const auto& q = c.queue;
  fmt::print("queue             plate-clear confirmation {}; ",
             q.require_plate_clear ? "required between jobs" : "not required");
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
  if (!check) {
    fmt::print(stderr, "fdmd: this build only checks its configuration: run fdmd --check\n\n{}",
               kUsage);
    return kExitUsage;
  }
  fdm::Result<fdm::daemon::Config> loaded = fdm::daemon::LoadConfig(config);
  if (!loaded) {
    fmt::print(stderr, "{}\n", loaded.error().message());
    if (loaded.error().code() == fdm::StatusCode::kNotFound) return kExitNoInput;
    return kExitConfig;
  }
  PrintSummary(*loaded);
  return kExitOk;
}
