// The API transport's cost: the round trip of a small JSON GET over the Unix socket through the
// real server and client (one keep-alive connection; p50 and p99 reported as counters), and the
// memory of an idle server with and without open keep-alive connections (resident set of this
// process, from /proc/self/status; the idle connections are held by raw sockets).
//
//   build/bin/api_bench --benchmark_counters_tabular=true
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <benchmark/benchmark.h>
#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/io_context.hpp>

#include "fdm/api/api_client.h"
#include "fdm/api/server.h"

namespace {

using namespace fdm::api;

// Resident set size of this process in KiB.
double RssKib() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("VmRSS:", 0) == 0) return std::stod(line.substr(6));
  }
  return 0;
}

// A server with one route on a socket in a fresh temporary folder, run by one thread.
class BenchServer {
 public:
  BenchServer() : work_(boost::asio::make_work_guard(io_)) {
    dir_ = std::filesystem::temp_directory_path() / ("fdm_api_bench." + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
    Router router;
    (void)router.Add("GET", "/v1/jobs/{id}", [](const Request& r) {
      return Response::Json({{"id", r.Param("id")}, {"state", "printing"}, {"progress", 0.42}});
    });
    ServerOptions options;
    options.unix_socket.path = path();
    auto server = Server::Start(io_, std::move(router), options);
    if (!server) {
      error_ = server.error().ToString();
      return;
    }
    server_ = std::move(*server);
    thread_ = std::thread([this] { io_.run(); });
  }
  ~BenchServer() {
    server_.reset();
    work_.reset();
    io_.stop();
    if (thread_.joinable()) thread_.join();
    std::filesystem::remove_all(dir_);
  }
  std::string path() const { return (dir_ / "api.sock").string(); }
  const std::string& error() const { return error_; }

 private:
  boost::asio::io_context io_;
  std::optional<boost::asio::executor_work_guard<boost::asio::io_context::executor_type>> work_;
  std::filesystem::path dir_;
  std::unique_ptr<Server> server_;
  std::thread thread_;
  std::string error_;
};

void BM_SmallJsonGet(benchmark::State& state) {
  BenchServer server;
  if (!server.error().empty()) return state.SkipWithError(server.error().c_str());
  ApiClient client = ApiClient::Unix(server.path());
  std::vector<double> micros;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    auto r = client.Get("/v1/jobs/job-42");
    const auto end = std::chrono::steady_clock::now();
    if (!r || r->status != 200) return state.SkipWithError("request failed");
    benchmark::DoNotOptimize(r->body.data());
    micros.push_back(std::chrono::duration<double, std::micro>(end - start).count());
  }
  std::sort(micros.begin(), micros.end());
  auto at = [&](double q) { return micros[static_cast<size_t>(q * (micros.size() - 1))]; };
  state.counters["p50_us"] = at(0.50);
  state.counters["p99_us"] = at(0.99);
}

void BM_IdleServerMemory(benchmark::State& state) {
  for (auto _ : state) {
    const double before = RssKib();
    BenchServer server;
    if (!server.error().empty()) return state.SkipWithError(server.error().c_str());
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    const double idle = RssKib();
    // 50 kept-alive connections, each after one request, held by raw sockets (whose buffers
    // are the kernel's, so the growth is the server's).
    std::vector<int> fds;
    for (int i = 0; i < 50; ++i) {
      const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
      sockaddr_un addr{};
      addr.sun_family = AF_UNIX;
      const std::string p = server.path();
      std::memcpy(addr.sun_path, p.data(), p.size());
      if (::connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)) != 0) {
        return state.SkipWithError("connect failed");
      }
      const std::string_view req = "GET /v1/jobs/x HTTP/1.1\r\nHost: fdmd\r\n\r\n";
      std::array<char, 4096> buf{};
      if (::send(fd, req.data(), req.size(), MSG_NOSIGNAL) != static_cast<ssize_t>(req.size()) ||
          ::recv(fd, buf.data(), buf.size(), 0) <= 0) {
        return state.SkipWithError("request failed");
      }
      fds.push_back(fd);
    }
    const double with_connections = RssKib();
    for (const int fd : fds) ::close(fd);
    state.counters["process_rss_kib"] = idle;
    state.counters["server_kib"] = idle - before;
    state.counters["per_connection_kib"] = (with_connections - idle) / 50;
  }
}

// Memory first, so that the server's growth is not hidden in what the latency run touched.
BENCHMARK(BM_IdleServerMemory)->Iterations(1);
BENCHMARK(BM_SmallJsonGet)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
