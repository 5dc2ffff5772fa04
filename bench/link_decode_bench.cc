// Writes a large link recording (a host streaming a program to a machine, both directions, with
// some line noise) for measuring `fdmctl link decode` on it:
//
//   build/bin/link_decode_bench OUT.rec [COMMANDS]      (default 2,600,000 commands, 44 MB)
//   /usr/bin/time -v build/bin/fdmctl link decode OUT.rec > /dev/null
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "fdm/hwlink/host_session.h"
#include "fdm/hwlink/machine_session.h"
#include "fdm/hwlink/recorder.h"

namespace {

using namespace fdm::hwlink;

int Run(const std::string& path, uint64_t commands) {
  fdm::Result<std::unique_ptr<Recorder>> rec = Recorder::Open(path);
  if (!rec) {
    std::fprintf(stderr, "link_decode_bench: %s\n", rec.error().message().c_str());
    return 1;
  }
  HostSession host;
  MachineConfig mc;
  mc.capacity = 256;
  MachineSession machine(mc);
  std::mt19937 rng(3);
  TimePoint now{};
  uint64_t submitted = 0;
  std::vector<uint8_t> h, m;
  while (machine.exec_next() < commands) {
    // Keep a few thousand commands queued, as a planner streaming a program does.
    while (submitted < commands && submitted < machine.exec_next() + 4096) {
      const auto x = static_cast<int32_t>(rng() % 250000);
      (void)host.Submit(Road{400, 1800, {{x, 1000}, {x + 400, 1300}}});
      ++submitted;
    }
    h.clear();
    m.clear();
    host.TakeOutbox(now, h);
    if (rng() % 64 == 0) h.insert(h.begin(), {0x11, kSync, 0x22});  // line noise
    (*rec)->Record(Direction::kHostToMachine, h, now);
    machine.OnBytes(h, now);
    while (machine.CanExecute()) machine.PopExecuted(now);
    machine.TakeOutbox(now, m);
    (*rec)->Record(Direction::kMachineToHost, m, now);
    host.OnBytes(m, now);
    now += std::chrono::microseconds(500);
    if (host.NextDeadline() <= now) host.OnTimer(now);
    if (machine.NextDeadline() <= now) machine.OnTimer(now);
  }
  fdm::Status flushed = (*rec)->Flush();
  if (!flushed.ok()) {
    std::fprintf(stderr, "link_decode_bench: %s\n", flushed.message().c_str());
    return 1;
  }
  std::printf("%s: %llu commands recorded\n", path.c_str(),
              static_cast<unsigned long long>(commands));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || argc > 3) {
    std::fprintf(stderr, "usage: link_decode_bench OUT.rec [COMMANDS]\n");
    return 64;
  }
  const uint64_t commands = argc == 3 ? std::strtoull(argv[2], nullptr, 10) : 2'600'000;
  return Run(argv[1], commands);
}
