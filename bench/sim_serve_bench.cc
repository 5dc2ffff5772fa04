// fdm-sim serve against its line: does the simulator keep up with a host streaming at 250000
// baud, on less than one core? A host process (HostSession on SerialTransport, forked before any
// thread starts) streams a program of short roads to the served machine (the Server library
// with --speed max, paced at the baud rate) over a real pty. The simulator's process measures
// its own CPU time, so the host's work is not counted.
//
// Prints commands per second received against what the line can carry for these commands
// (its rate divided by their encoded bytes), and CPU seconds per wall second.
//
// Usage: build/bin/sim_serve_bench [--commands N] [--baud B]
#include <fmt/format.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "fdm/hwlink/commands.h"
#include "fdm/hwlink/host_session.h"
#include "fdm/hwlink/serial_transport.h"
#include "fdm/sim/serve.h"

namespace {

using namespace std::chrono_literals;
using fdm::hwlink::Command;
using Clock = std::chrono::steady_clock;

// Layers of short roads, as a contour-filled part gives: travel, road of 1 to 4 points.
std::vector<Command> MakeProgram(size_t n) {
  std::mt19937 rng(42);
  std::vector<Command> p = {fdm::hwlink::Home{}, fdm::hwlink::SetTemperature{
                                                     fdm::hwlink::Heater::kLiquefier, 2700, true}};
  uint32_t z = 0;
  while (p.size() + 1 < n) {
    if (p.size() % 200 == 2) p.push_back(fdm::hwlink::ZStep{z += 254, 254});
    const int32_t x = 20000 + static_cast<int32_t>(rng() % 20000);
    const int32_t y = 20000 + static_cast<int32_t>(rng() % 20000);
    if (rng() % 4 == 0) {
      p.push_back(fdm::hwlink::Travel{{x, y}, 2000});
      continue;
    }
    fdm::hwlink::Road r{600, 3000, {{x, y}}};
    for (uint32_t k = rng() % 4; k > 0; --k) {
      r.points.push_back({x + static_cast<int32_t>(rng() % 2000), y + 700});
    }
    p.push_back(std::move(r));
  }
  p.push_back(fdm::hwlink::End{});
  return p;
}

size_t EncodedBytes(const std::vector<Command>& program) {
  std::vector<uint8_t> out;
  for (const Command& c : program) {
    if (!fdm::hwlink::EncodeCommand(c, out).ok()) std::abort();
  }
  return out.size();
}

// The host's process: streams the program through the symlink, exits 0 once the machine
// reports every command executed (1 after 120 s).
[[noreturn]] void RunHost(const std::string& link, const std::vector<Command>& program,
                          uint32_t baud) {
  for (int i = 0; i < 5000 && !std::filesystem::exists(link); ++i) std::this_thread::sleep_for(1ms);
  fdm::hwlink::HostSession host;
  std::atomic<uint64_t> exec{0};
  fdm::hwlink::SerialOptions o;
  o.device = link;
  o.baud = baud;
  auto t = fdm::hwlink::SerialTransport::Start(
      o, host, [&](fdm::hwlink::TimePoint) { exec = host.exec_next(); });
  if (!t) {
    fmt::print(stderr, "host: {}\n", t.error().ToString());
    _exit(1);
  }
  (*t)->Post([&] {
    for (const Command& c : program) (void)host.Submit(c);
  });
  for (int i = 0; i < 120000 && exec < program.size(); ++i) std::this_thread::sleep_for(1ms);
  const bool done = exec == program.size();
  (*t)->Stop();
  _exit(done ? 0 : 1);
}

double CpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_utime.tv_sec + u.ru_stime.tv_sec + (u.ru_utime.tv_usec + u.ru_stime.tv_usec) * 1e-6;
}

}  // namespace

int main(int argc, char** argv) {
  size_t commands = 10000;
  uint32_t baud = 250000;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (std::strcmp(argv[i], "--commands") == 0) commands = std::strtoul(argv[i + 1], nullptr, 10);
    if (std::strcmp(argv[i], "--baud") == 0) baud = std::strtoul(argv[i + 1], nullptr, 10);
  }
  if (commands < 10 || baud < 300) {
    fmt::print(stderr, "usage: sim_serve_bench [--commands N (at least 10)] [--baud B]\n");
    return 64;
  }
  const std::vector<Command> program = MakeProgram(commands);
  const std::string link =
      (std::filesystem::temp_directory_path() / fmt::format("sim_serve_bench_{}", getpid()))
          .string();
  const pid_t child = fork();
  if (child == 0) RunHost(link, program, baud);

  fdm::sim::ServeOptions options;
  options.link.speed = std::numeric_limits<double>::infinity();
  options.link.baud = baud;
  options.link.machine.capacity = 256;
  options.link_path = link;
  std::atomic<int64_t> first_ns{-1}, last_ns{0};
  const double cpu0 = CpuSeconds();
  const auto wall0 = Clock::now();
  auto server = fdm::sim::Server::Start(options, [&](uint64_t, const Command&) {
    const int64_t t = (Clock::now() - wall0).count();
    if (first_ns < 0) first_ns = t;
    last_ns = t;
  });
  if (!server) {
    fmt::print(stderr, "{}\n", server.error().ToString());
    kill(child, SIGTERM);
    return 1;
  }
  int status = 0;
  waitpid(child, &status, 0);
  const double wall = std::chrono::duration<double>(Clock::now() - wall0).count();
  (*server)->Stop();
  const double cpu = CpuSeconds() - cpu0;
  const fdm::sim::BuildReport report = (*server)->FinalReport();
  server->reset();
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0 || report.commands_executed != commands) {
    fmt::print(stderr, "the host did not see all {} commands executed ({} were)\n", commands,
               report.commands_executed);
    return 1;
  }
  const double streaming = (last_ns - first_ns) * 1e-9;
  const double bytes_per_command = static_cast<double>(EncodedBytes(program)) / commands;
  const double line_commands_s = baud / 10.0 / bytes_per_command;
  const double received_s = commands / streaming;
  fmt::print(
      "sim_serve_bench: {} commands ({:.1f} bytes each encoded) at {} baud over a pty\n"
      "  received and executed: {:.0f} commands/s; the line carries at most {:.0f} commands/s "
      "of them (payload alone): {:.1f} %\n"
      "  simulator CPU: {:.3f} s in {:.3f} s wall = {:.3f} CPU s per wall s\n"
      "  {}\n",
      commands, bytes_per_command, baud, received_s, line_commands_s,
      100.0 * received_s / line_commands_s, cpu, wall, cpu / wall,
      cpu / wall < 1.0 && received_s > 0.8 * line_commands_s ? "PASS: keeps up on under one core"
                                                             : "FAIL");
  return 0;
}
