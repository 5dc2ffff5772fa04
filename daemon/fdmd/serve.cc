#include "serve.h"

#include <signal.h>

#include <atomic>
#include <chrono>
#include <set>
#include <string>
#include <thread>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <boost/asio/io_context.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/signal_set.hpp>
#include <boost/asio/steady_timer.hpp>

#include "daemon.h"
#include "fdm/api/server.h"
#include "fdm/common/input_file.h"
#include "fdm/routes/routes.h"
#include "fdm/systemd/logger.h"
#include "fdm/systemd/notify.h"
#include "fdm/systemd/watchdog.h"

namespace fdm::fdmd {
namespace {

namespace asio = boost::asio;
constexpr int kExitUnavailable = 69;  // EX_UNAVAILABLE
constexpr int kExitConfig = 78;
constexpr auto kShutdownPause = std::chrono::seconds(50);  // within the unit's stop timeout
constexpr auto kStopGrace = std::chrono::seconds(2);

// One logger for the process: the journal's priorities under systemd, "fdmd: warning: ..." on a
// terminal.
systemd::Logger& TheLog() {
  static systemd::Logger logger;
  return logger;
}

// What systemd's STATUS= shows: each machine's link and activity.
std::string StatusLine(Daemon& daemon) {
  std::string line;
  for (const routes::MachineState& m : daemon.Machines()) {
    if (!line.empty()) line += "; ";
    line += fmt::format("{}: {}, {}", m.name, m.link, m.activity);
    if (m.job) line += fmt::format(" (job {})", *m.job);
  }
  return line;
}

Result<std::string> ReadToken(const std::string& path) {
  FDM_ASSIGN_OR_RETURN(InputFile f, InputFile::Read(path, 4096));
  std::string token(f.bytes());
  while (!token.empty() && (token.back() == '\n' || token.back() == '\r' || token.back() == ' ')) {
    token.pop_back();
  }
  if (token.size() < 16) {
    return Status::DataError(
        fmt::format("{}: the API token must be at least 16 bytes (it has {})", path, token.size()));
  }
  return token;
}

// What a reload changes and what waits for a restart, in words ("" when nothing changed).
std::string Changes(const daemon::Config& now, const daemon::Config& file) {
  std::vector<std::string> applied, later;
  const auto& a = now.queue;
  const auto& b = file.queue;
  if (a.require_plate_clear != b.require_plate_clear ||
      a.plate_sensor_confirms_clear != b.plate_sensor_confirms_clear ||
      a.default_not_before != b.default_not_before || a.max_parts_bytes != b.max_parts_bytes) {
    applied.emplace_back("the queue policy");
  }
  if (now.state_directory != file.state_directory) later.emplace_back("state_directory");
  if (now.calibration_db != file.calibration_db) later.emplace_back("calibration_db");
  if (now.api.socket != file.api.socket || now.api.tcp_port != file.api.tcp_port ||
      now.api.token_file != file.api.token_file) {
    later.emplace_back("api");
  }
  bool machines_same = now.machines.size() == file.machines.size();
  for (size_t i = 0; machines_same && i < now.machines.size(); ++i) {
    const daemon::MachineConfig &m = now.machines[i], &n = file.machines[i];
    machines_same =
        m.name == n.name && m.device == n.device && m.baud == n.baud && m.profile == n.profile &&
        m.envelope_mm == n.envelope_mm && m.link.window_frames == n.link.window_frames &&
        m.link.heartbeat == n.link.heartbeat && m.link.link_timeout == n.link.link_timeout &&
        m.link.retransmit_initial == n.link.retransmit_initial &&
        m.link.reconnect_max == n.link.reconnect_max;
  }
  if (!machines_same) later.emplace_back("machines");
  std::string out;
  if (!applied.empty()) out += fmt::format("applied: {}", fmt::join(applied, ", "));
  if (!later.empty()) {
    if (!out.empty()) out += "; ";
    out += fmt::format("changes to {} take effect when fdmd is restarted", fmt::join(later, ", "));
  }
  return out;
}

}  // namespace

Status CheckBeyondTheFile(const daemon::Config& config) {
  std::string problems;
  auto add = [&](const Status& s) {
    if (!problems.empty()) problems += '\n';
    problems += s.message();
  };
  if (config.api.tcp_port) {
    if (Result<std::string> t = ReadToken(config.api.token_file); !t) add(t.error());
  }
  std::set<std::string> seen;
  for (const daemon::MachineConfig& m : config.machines) {
    if (!seen.insert(m.profile).second) continue;
    if (Result<pipeline::CalibratedProfile> p = LoadProfile(config.calibration_db, m.profile); !p) {
      add(p.error().WithContext(fmt::format("machine '{}'", m.name)));
    }
  }
  if (problems.empty()) return Status::Ok();
  return Status::DataError(problems);
}

int Serve(const daemon::Config& config_at_start) {
  // The signals are taken from the start: one that arrives while fdmd starts waits for the
  // loop below, instead of ending the process with the default action (SIGHUP's is to end it).
  asio::io_context io;
  asio::signal_set signals(io, SIGTERM, SIGINT, SIGHUP);
  // The routes read the queue policy from here on the API's thread, where a reload changes it.
  daemon::Config config = config_at_start;
  if (Status s = CheckBeyondTheFile(config); !s.ok()) {
    TheLog().Error(s.message());
    return kExitConfig;
  }
  auto topic = std::make_shared<api::EventTopic>();
  DaemonOptions options;
  options.log = [](std::string_view line) { TheLog().Info(line); };
  Result<std::unique_ptr<Daemon>> daemon = Daemon::Start(config, topic, options);
  if (!daemon) {
    TheLog().Error(daemon.error().message());
    return kExitUnavailable;
  }
  jobstore::JobStoreOptions store_options;
  store_options.max_parts_bytes = config.queue.max_parts_bytes;
  Result<jobstore::JobStore> store =
      jobstore::JobStore::Open(config.state_directory, store_options);
  if (!store) {
    TheLog().Error(store.error().message());
    return kExitUnavailable;
  }

  api::Router router;
  routes::RoutesContext context;
  context.store = &*store;
  context.control = daemon->get();
  context.events = topic;
  context.config = &config;
  context.version = FDM_VERSION;
  if (Status s = routes::AddRoutes(router, context); !s.ok()) {
    TheLog().Error(s.message());
    return 1;
  }
  api::ServerOptions so;
  so.unix_socket.path = config.api.socket;
  // An upload may be as large as the queue policy allows all of a job's parts to be.
  so.limits.max_body_bytes =
      std::max<uint64_t>(so.limits.max_body_bytes, config.queue.max_parts_bytes);
  if (config.api.tcp_port) {
    Result<std::string> token = ReadToken(config.api.token_file);
    if (!token) {
      TheLog().Error(token.error().message());
      return kExitConfig;
    }
    so.tcp = api::TcpOptions{"127.0.0.1", *config.api.tcp_port, *token};
  }
  so.log = [](std::string_view line) { TheLog().Warning(fmt::format("api: {}", line)); };
  Result<std::unique_ptr<api::Server>> server = api::Server::Start(io, std::move(router), so);
  if (!server) {
    TheLog().Error(server.error().message());
    return kExitUnavailable;
  }
  TheLog().Info(fmt::format("serving on {} with {} machine{}", config.api.socket,
                            config.machines.size(), config.machines.size() == 1 ? "" : "s"));

  std::atomic<bool> stopping{false};
  std::thread shutdown;
  Daemon& work = **daemon;
  std::function<void(const boost::system::error_code&, int)> on_signal =
      [&](const boost::system::error_code& ec, int sig) {
        if (ec) return;
        if (sig == SIGHUP) {
          (void)systemd::NotifyReloading("checking the configuration file again");
          Result<daemon::Config> again = daemon::LoadConfig(config.file);
          if (!again) {
            TheLog().Warning("the configuration was not reloaded (the running one stays): " +
                             again.error().message());
          } else {
            const std::string changes = Changes(config, *again);
            config.queue = again->queue;
            work.SetQueuePolicy(config.queue);
            TheLog().Info(changes.empty() ? std::string("reloaded: nothing changed")
                                          : "reloaded: " + changes);
          }
          (void)systemd::NotifyReady(StatusLine(work));
          signals.async_wait(on_signal);
          return;
        }
        if (stopping.exchange(true)) return;
        (void)systemd::NotifyStopping("pausing builds at their next safe point");
        TheLog().Info(fmt::format("{}: pausing builds at their next safe point",
                                  sig == SIGTERM ? "SIGTERM" : "SIGINT"));
        shutdown = std::thread([&] {
          if (!work.Shutdown(kShutdownPause)) {
            TheLog().Warning(
                "a build did not reach its safe point in time; it becomes interrupted at the "
                "next start, which asks the machine where it is");
          }
          asio::post(io, [&] { (*server)->Stop(kStopGrace, [&] { io.stop(); }); });
        });
      };
  signals.async_wait(on_signal);

  // The watchdog is fed from the API's loop, and only while every machine's runner answers: a
  // stuck loop or runner stops the pings and systemd restarts fdmd.
  Result<std::optional<systemd::WatchdogRequest>> watchdog = systemd::RequestedWatchdog();
  if (!watchdog) TheLog().Warning(watchdog.error().message());
  const auto tick =
      (watchdog && *watchdog)
          ? std::chrono::duration_cast<std::chrono::milliseconds>((*watchdog)->ping_interval)
          : std::chrono::milliseconds(5000);
  asio::steady_timer timer(io);
  std::string last_status;
  std::function<void()> arm = [&] {
    timer.expires_after(tick);
    timer.async_wait([&](const boost::system::error_code& ec) {
      if (ec || stopping) return;
      const std::string status = StatusLine(work);
      if (status != last_status) {
        (void)systemd::NotifyStatus(status);
        last_status = status;
      }
      if (watchdog && *watchdog && work.Responsive()) (void)systemd::NotifyWatchdog();
      arm();
    });
  };
  arm();
  (void)systemd::NotifyReady(StatusLine(work));
  io.run();
  if (shutdown.joinable()) shutdown.join();
  server->reset();
  daemon->reset();
  TheLog().Info("stopped");
  return 0;
}

}  // namespace fdm::fdmd
