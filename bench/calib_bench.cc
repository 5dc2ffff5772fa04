// The toolpath planner's load on the calibration database: 100,000 flow lookups (a large build's
// roads) over a FlowModel loaded once from a real database file. Also times the load itself and
// a measured fit.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "fdm/calibdb/calibration_block.h"
#include "fdm/calibdb/database.h"
#include "fdm/calibdb/defaults.h"
#include "fdm/calibdb/stored_flow_model.h"

namespace {

using namespace fdm;
using namespace fdm::calibdb;

constexpr int kLookups = 100000;

// A database file with the defaults and an activated fit of 64 measurements, removed at exit.
class BenchDb {
 public:
  BenchDb() {
    std::string pattern = (std::filesystem::temp_directory_path() / "calib-bench-XXXXXX").string();
    dir_ = ::mkdtemp(pattern.data()) ? pattern : ".";
    path_ = dir_ + "/bench.sqlite";
    Result<CalibrationDb> db = CalibrationDb::Open(path_);
    if (!db) return;
    Result<CalibrationRun> run =
        db->CreateRun(kDefaultProfileName, FlowSetting::kDefault, "bench", "");
    if (!run) return;
    std::vector<Measurement> ms;
    const double v = DefaultProfileSpec().head_speed_mm_per_s;
    for (Length h : CalibrationBlockThicknesses()) {
      for (int i = 0; i < 16; ++i) {
        Measurement m;
        m.thickness = h;
        m.width = Length::Mm(0.40 + 0.03 * i + 0.002 * (i % 3));
        m.flow_mm3_per_s = (0.40 + 0.03 * i) * h.mm() * v * 0.95;
        ms.push_back(m);
      }
    }
    if (!db->AddMeasurements(run->id, ms, "bench")) return;
    Result<FitRecord> fit = db->Fit(kDefaultProfileName, {}, "bench");
    if (fit) ok_ = db->Activate(fit->id, "bench").has_value();
  }
  ~BenchDb() {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  const std::string& path() const { return path_; }
  bool ok() const { return ok_; }

 private:
  std::string dir_, path_;
  bool ok_ = false;
};

BenchDb& Db() {
  static BenchDb db;
  return db;
}

void BM_LoadFlowModel(benchmark::State& state) {
  if (!Db().ok()) return state.SkipWithError("could not build the benchmark database");
  for (auto _ : state) {
    Result<CalibrationDb> db = CalibrationDb::Open(Db().path());
    Result<std::unique_ptr<StoredFlowModel>> model = LoadFlowModel(*db, kDefaultProfileName);
    benchmark::DoNotOptimize(model);
  }
}
BENCHMARK(BM_LoadFlowModel)->Unit(benchmark::kMillisecond);

// 100,000 FlowRate calls cycling over the four thicknesses and widths across each range.
void BM_FlowLookups100k(benchmark::State& state) {
  if (!Db().ok()) return state.SkipWithError("could not build the benchmark database");
  Result<CalibrationDb> db = CalibrationDb::Open(Db().path());
  Result<std::unique_ptr<StoredFlowModel>> loaded = LoadFlowModel(*db, kDefaultProfileName);
  if (!loaded) return state.SkipWithError(loaded.error().message().c_str());
  const slicer::FlowModel& model = **loaded;
  std::vector<std::pair<Length, Length>> asks;
  for (Length h : model.Thicknesses()) {
    const slicer::WidthRange r = *model.RoadWidthRange(h);
    for (int i = 0; i < 250; ++i) {
      asks.push_back({h, Length::Mm(r.min.mm() + (r.max.mm() - r.min.mm()) * i / 249.0)});
    }
  }
  int failed = 0;
  for (auto _ : state) {
    double sum = 0.0;
    for (int i = 0; i < kLookups; ++i) {
      const auto& [h, w] = asks[static_cast<size_t>(i) % asks.size()];
      Result<double> q = model.FlowRate(h, w);
      if (q) {
        sum += *q;
      } else {
        ++failed;
      }
    }
    benchmark::DoNotOptimize(sum);
  }
  if (failed) state.SkipWithError("a lookup inside the range failed");
  state.counters["lookups_per_s"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * kLookups, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_FlowLookups100k)->Unit(benchmark::kMillisecond);

void BM_FitContinuous(benchmark::State& state) {
  if (!Db().ok()) return state.SkipWithError("could not build the benchmark database");
  Result<CalibrationDb> db = CalibrationDb::Open(Db().path());
  Result<std::vector<Measurement>> ms = db->ListMeasurements(1);
  std::vector<FitPoint> points;
  for (const Measurement& m : *ms) points.push_back({m.thickness, m.flow_mm3_per_s, m.width});
  for (auto _ : state) {
    benchmark::DoNotOptimize(FitFlowCurves(
        points, {FlowModelKind::kContinuous, 1, DefaultProfileSpec().head_speed_mm_per_s}));
  }
}
BENCHMARK(BM_FitContinuous)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
