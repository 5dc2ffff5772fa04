#include "serve.h"

#include <signal.h>

#include <atomic>
#include <chrono>
#include <set>
#include <string>
#include <thread>

#include <fmt/format.h>
#include <boost/asio/io_context.hpp>
#include <boost/asio/signal_set.hpp>
#include <boost/asio/steady_timer.hpp>

#include "daemon.h"
#include "fdm/api/server.h"
#include "fdm/common/input_file.h"
#include "fdm/routes/api_routes.h"

namespace fdm::fdmd {
namespace {

namespace asio = boost::asio;
constexpr int kExitUnavailable = 69;  // EX_UNAVAILABLE
constexpr int kExitConfig = 78;
constexpr auto kShutdownPause = std::chrono::seconds(50);  // within the unit's stop timeout
constexpr auto kStopGrace = std::chrono::seconds(2);

void Log(std::string_view level, std::string_view line) {
  fmt::print(stderr, "fdmd: {}{}\n", level, line);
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

int Serve(const daemon::Config& config) {
  if (Status s = CheckBeyondTheFile(config); !s.ok()) {
    Log("error: ", s.message());
    return kExitConfig;
  }
  auto topic = std::make_shared<api::EventTopic>();
  DaemonOptions options;
  options.log = [](std::string_view line) { Log("", line); };
  Result<std::unique_ptr<Daemon>> daemon = Daemon::Start(config, topic, options);
  if (!daemon) {
    Log("error: ", daemon.error().message());
    return kExitUnavailable;
  }
  Result<jobstore::JobStore> store = jobstore::JobStore::Open(config.state_directory);
  if (!store) {
    Log("error: ", store.error().message());
    return kExitUnavailable;
  }

  asio::io_context io;
  api::Router router;
  routes::RoutesContext context;
  context.store = &*store;
  context.control = daemon->get();
  context.events = topic;
  context.config = &config;
  if (Status s = routes::AddRoutes(router, context); !s.ok()) {
    Log("error: ", s.message());
    return 1;
  }
  api::ServerOptions so;
  so.unix_socket.path = config.api.socket;
  if (config.api.tcp_port) {
    Result<std::string> token = ReadToken(config.api.token_file);
    if (!token) {
      Log("error: ", token.error().message());
      return kExitConfig;
    }
    so.tcp = api::TcpOptions{"127.0.0.1", *config.api.tcp_port, *token};
  }
  so.log = [](std::string_view line) { Log("api: ", line); };
  Result<std::unique_ptr<api::Server>> server = api::Server::Start(io, std::move(router), so);
  if (!server) {
    Log("error: ", server.error().message());
    return kExitUnavailable;
  }
  Log("", fmt::format("serving on {} with {} machine{}", config.api.socket, config.machines.size(),
                      config.machines.size() == 1 ? "" : "s"));

  std::atomic<bool> stopping{false};
  std::thread shutdown;
  asio::signal_set signals(io, SIGTERM, SIGINT, SIGHUP);
  std::function<void(const boost::system::error_code&, int)> on_signal =
      [&](const boost::system::error_code& ec, int sig) {
        if (ec) return;
        if (sig == SIGHUP) {
          Result<daemon::Config> again = daemon::LoadConfig(config.file);
          if (!again) {
            Log("warning: ", "the configuration was not reloaded: " + again.error().message());
          } else {
            Log("",
                "the configuration file checks out; its changes take effect when fdmd is "
                "restarted");
          }
          signals.async_wait(on_signal);
          return;
        }
        if (stopping.exchange(true)) return;
        Log("", fmt::format("{}: pausing builds at their next safe point",
                            sig == SIGTERM ? "SIGTERM" : "SIGINT"));
        shutdown = std::thread([&] {
          const bool paused = (*daemon)->Shutdown(kShutdownPause);
          if (!paused) Log("warning: ", "a build did not reach its safe point; it is interrupted");
          asio::post(io, [&] { (*server)->Stop(kStopGrace, [&] { io.stop(); }); });
        });
      };
  signals.async_wait(on_signal);
  io.run();
  if (shutdown.joinable()) shutdown.join();
  server->reset();
  daemon->reset();
  Log("", "stopped");
  return 0;
}

}  // namespace fdm::fdmd
