// Roads of one layer as the part grows: discs of 12.5 to 100 mm across (area x4 each step), at
// the thinnest and thickest calibrated layers, raster and contour fill, with and without gap
// fill. The disc has the contour a 1,000,000-facet sphere gives (2000 points around), so the
// figures are those of the 100 mm sphere's widest layers; time per z step grows with the area
// through the number of roads (raster: with the diameter; contour: with the area).
#include <benchmark/benchmark.h>

#include <cmath>
#include <numbers>

#include "fdm/calibdb/defaults.h"
#include "fdm/calibdb/stored_flow_model.h"
#include "fdm/roads/layer_roads.h"
#include "fdm/roads/road_order.h"

namespace {

using namespace fdm;

std::vector<slicer::Contour> Disc(double diameter_mm) {
  slicer::Contour c;
  for (int i = 0; i < 2000; ++i) {
    const double a = 2 * std::numbers::pi * i / 2000;
    c.points.push_back({diameter_mm / 2 * std::cos(a), diameter_mm / 2 * std::sin(a)});
  }
  c.area_mm2 = slicer::SignedArea(c.points);
  c.bounds = slicer::BoundsOf(c.points);
  return {c};
}

const slicer::FlowModel& Model() {
  static auto model =
      calibdb::StoredFlowModel::FromCurves(calibdb::kDefaultProfileName, calibdb::DefaultCurves());
  return **model;
}

// Args: diameter (mm), thickness (1/10000 in), fill (0 raster, 1 contour), gap fill (0, 1).
void BM_LayerRoads(benchmark::State& state) {
  const auto disc = Disc(static_cast<double>(state.range(0)));
  const Length h = Length::In(state.range(1) / 10000.0);
  roads::RoadOptions o;
  o.fill = state.range(2) ? roads::FillStyle::kContour : roads::FillStyle::kRaster;
  o.gap_fill = state.range(3) != 0;
  size_t roads = 0;
  int layer = 0;
  for (auto _ : state) {
    Result<roads::LayerRoads> l = roads::PlanLayerRoads(disc, h, Model(), o, layer++);
    if (!l) {
      state.SkipWithError(l.error().message().c_str());
      return;
    }
    roads = 0;
    for (const roads::Island& i : l->islands) roads += i.roads.size();
    benchmark::DoNotOptimize(roads);
  }
  state.counters["roads"] = static_cast<double>(roads);
  state.counters["area_mm2"] = std::numbers::pi * std::pow(state.range(0) / 2.0, 2);
}
BENCHMARK(BM_LayerRoads)
    ->ArgsProduct({{12, 25, 50, 100}, {50, 150}, {0}, {0, 1}})
    ->ArgsProduct({{25, 100}, {50}, {1}, {1}})
    ->Unit(benchmark::kMillisecond);

// Ordering the roads of one layer for travel.
void BM_OrderRoads(benchmark::State& state) {
  const auto disc = Disc(static_cast<double>(state.range(0)));
  Result<roads::LayerRoads> l =
      roads::PlanLayerRoads(disc, Length::In(0.005), Model(), roads::RoadOptions{}, 0);
  if (!l) {
    state.SkipWithError(l.error().message().c_str());
    return;
  }
  const roads::LayerRoads* layers[] = {&*l};
  for (auto _ : state) benchmark::DoNotOptimize(roads::OrderRoads(layers, {0, 0}));
}
BENCHMARK(BM_OrderRoads)->Arg(25)->Arg(100)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
