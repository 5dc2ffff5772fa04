// Micro-benchmarks of the link's pure parts: CRC-32, frame encoding and decoding, command
// encoding, and a host and machine session exchanging commands with no wire in between.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "fdm/hwlink/commands.h"
#include "fdm/hwlink/crc32.h"
#include "fdm/hwlink/frame_codec.h"
#include "fdm/hwlink/host_session.h"
#include "fdm/hwlink/machine_session.h"

namespace {

using namespace fdm::hwlink;

std::vector<uint8_t> RandomBytes(size_t n) {
  std::mt19937 rng(5);
  std::vector<uint8_t> v(n);
  for (uint8_t& b : v) b = static_cast<uint8_t>(rng());
  return v;
}

void BM_Crc32(benchmark::State& state) {
  std::vector<uint8_t> data = RandomBytes(static_cast<size_t>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(Crc32(data));
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) * state.range(0));
}
BENCHMARK(BM_Crc32)->Arg(16)->Arg(240);

void BM_EncodeFrame(benchmark::State& state) {
  std::vector<uint8_t> payload = RandomBytes(240), out;
  for (auto _ : state) {
    out.clear();
    AppendFrame(out, FrameType::kData, 42, payload);
    benchmark::DoNotOptimize(out.data());
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) * 240);
}
BENCHMARK(BM_EncodeFrame);

void BM_DecodeFrames(benchmark::State& state) {
  std::vector<uint8_t> stream;
  for (int i = 0; i < 64; ++i) AppendFrame(stream, FrameType::kData, 1, RandomBytes(240));
  for (auto _ : state) {
    FrameDecoder d;
    d.Feed(stream);
    int n = 0;
    while (d.Next()) ++n;
    benchmark::DoNotOptimize(n);
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * stream.size()));
}
BENCHMARK(BM_DecodeFrames);

void BM_EncodeRoad(benchmark::State& state) {
  Road road{400, 1800, {{1000, 2000}, {1500, 2100}, {1800, 2900}, {2500, 3000}}};
  std::vector<uint8_t> out;
  for (auto _ : state) {
    out.clear();
    benchmark::DoNotOptimize(EncodeCommand(road, out));
  }
}
BENCHMARK(BM_EncodeRoad);

// Commands through a host and a machine session, back to back: the protocol's CPU cost.
void BM_SessionsPerCommand(benchmark::State& state) {
  const int64_t batch = 10000;
  for (auto _ : state) {
    HostSession host;
    MachineConfig mc;
    mc.capacity = 256;
    MachineSession machine(mc);
    TimePoint now{};
    for (int64_t i = 0; i < batch; ++i) (void)host.Submit(Road{400, 1800, {{1000, 2000}}});
    std::vector<uint8_t> h, m;
    while (machine.exec_next() < static_cast<uint64_t>(batch)) {
      h.clear();
      m.clear();
      host.TakeOutbox(now, h);
      machine.OnBytes(h, now);
      while (machine.CanExecute()) machine.PopExecuted(now);
      machine.TakeOutbox(now, m);
      host.OnBytes(m, now);
      now += std::chrono::microseconds(100);
    }
  }
  state.SetItemsProcessed(state.iterations() * batch);
}
BENCHMARK(BM_SessionsPerCommand)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
