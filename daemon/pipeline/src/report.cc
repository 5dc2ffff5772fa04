#include "fdm/pipeline/report.h"
#include "fdm/common/units.h"

#include <fmt/format.h>

#include <cmath>
#include <iterator>

namespace fdm::pipeline {
namespace {

constexpr double kMm2PerIn2 = kMillimetresPerInch * kMillimetresPerInch;

const MethodResult* Find(const JobResult& r, slicer::SlicingMethod m) {
  for (const MethodResult& x : r.methods) {
    if (x.report.method == m) return &x;
  }
  return nullptr;
}

}  // namespace

std::string FormatDuration(double seconds) {
  const long long s = std::llround(std::max(0.0, seconds));
  return fmt::format("{}:{:02}:{:02}", s / 3600, (s / 60) % 60, s % 60);
}

std::string ReportTable(const JobResult& result) {
  std::string out;
  auto put = std::back_inserter(out);
  fmt::format_to(put, "{:<13} {:>8} {:>9} {:>11} {:>19} {:>10} {:>11} {:>12}\n", "method",
                 "z steps", "roads", "deposition", "travel (naive)", "volume", "est. time",
                 "area-passes");
  fmt::format_to(put, "{:<13} {:>8} {:>9} {:>11} {:>19} {:>10} {:>11} {:>12}\n", "", "", "", "m",
                 "m", "cm3", "h:mm:ss", "in2");
  for (const MethodResult& m : result.methods) {
    const MethodReport& r = m.report;
    const std::string travel =
        fmt::format("{:.2f} ({:.2f})", r.travel_mm / 1000.0, r.naive_travel_mm / 1000.0);
    fmt::format_to(put, "{:<13} {:>8} {:>9} {:>11.2f} {:>19} {:>10.3f} {:>11} {:>12.3f}\n",
                   slicer::SlicingMethodName(r.method), r.z_steps, r.roads,
                   r.deposition_mm / 1000.0, travel, r.volume_mm3 / 1000.0,
                   FormatDuration(r.time_s), r.area_passes_mm2 / kMm2PerIn2);
  }
  return out;
}

std::optional<MethodComparison> CompareMethods(const JobResult& result) {
  const MethodResult* m[3] = {Find(result, slicer::SlicingMethod::kUniform),
                              Find(result, slicer::SlicingMethod::kConventional),
                              Find(result, slicer::SlicingMethod::kLocal)};
  if (!m[0] || !m[1] || !m[2] || !(m[0]->report.fabrication_s > 0) ||
      !(m[0]->report.area_passes_mm2 > 0)) {
    return std::nullopt;
  }
  MethodComparison c;
  for (int i = 0; i < 3; ++i) {
    c.time_pct[i] = 100.0 * m[i]->report.fabrication_s / m[0]->report.fabrication_s;
    c.area_pct[i] = 100.0 * m[i]->report.area_passes_mm2 / m[0]->report.area_passes_mm2;
  }
  c.time_points = c.time_pct[1] - c.time_pct[2];
  c.area_points = c.area_pct[1] - c.area_pct[2];
  if (const MethodResult* s = Find(result, slicer::SlicingMethod::kLocalSplit)) {
    MethodComparison::Split& sp = c.split.emplace();
    sp.time_pct = 100.0 * s->report.fabrication_s / m[0]->report.fabrication_s;
    sp.area_pct = 100.0 * s->report.area_passes_mm2 / m[0]->report.area_passes_mm2;
    sp.time_points_conventional = c.time_pct[1] - sp.time_pct;
    sp.area_points_conventional = c.area_pct[1] - sp.area_pct;
    sp.time_points_local = c.time_pct[2] - sp.time_pct;
    sp.area_points_local = c.area_pct[2] - sp.area_pct;
  }
  return c;
}

std::string StepsCsv(const MethodResult& m) {
  std::string out = "step,z_mm,thicknesses_mm,roads,start_s,seconds,platform_s\n";
  auto put = std::back_inserter(out);
  const auto& times = m.program.time.steps;
  for (size_t i = 0; i < m.steps.size(); ++i) {
    std::string thicknesses;
    size_t roads = 0;
    for (const RoadGroup& g : m.steps[i].groups) {
      thicknesses += (thicknesses.empty() ? "" : " ") + fmt::format("{:.4f}", g.thickness_mm);
      roads += g.ordered.roads.size();
    }
    const StepTime t = i < times.size() ? times[i] : StepTime{};
    fmt::format_to(put, "{},{:.4f},{},{},{:.3f},{:.3f},{:.3f}\n", i, m.steps[i].z_mm, thicknesses,
                   roads, t.start_s, t.seconds, t.platform_s);
  }
  return out;
}

void WriteReportJson(JsonWriter& json, const JobResult& result) {
  json.BeginObject();
  json.Key("parts").BeginArray();
  for (const PartReport& p : result.parts) {
    json.BeginObject().Member("name", p.name);
    json.Member("fnv1a64", fmt::format("{:016x}", p.source.hash)).Member("bytes", p.source.bytes);
    json.Key("offset_mm").BeginArray().Number(p.offset_mm.x).Number(p.offset_mm.y);
    json.Number(p.offset_mm.z).EndArray();
    json.Member("volume_mm3", p.volume_mm3).Member("watertight", p.watertight).EndObject();
  }
  json.EndArray();
  json.Member("parts_volume_mm3", result.parts_volume_mm3);
  json.Member("slabs", static_cast<uint64_t>(result.slabs.slabs.size()));
  json.Key("warnings").BeginArray();
  for (const std::string& w : result.warnings) json.String(w);
  json.EndArray();
  json.Key("methods").BeginArray();
  for (const MethodResult& m : result.methods) {
    const MethodReport& r = m.report;
    json.BeginObject().Member("method", slicer::SlicingMethodName(r.method));
    json.Member("z_steps", r.z_steps).Member("layers", r.layers).Member("roads", r.roads);
    json.Member("deposition_mm", r.deposition_mm).Member("travel_mm", r.travel_mm);
    json.Member("naive_travel_mm", r.naive_travel_mm).Member("volume_mm3", r.volume_mm3);
    json.Member("estimated_time_s", r.time_s).Member("fabrication_time_s", r.fabrication_s);
    json.Member("area_passes_mm2", r.area_passes_mm2);
    json.Member("slivers", r.slivers).Member("sliver_area_mm2", r.sliver_area_mm2);
    const TimeEstimate& t = m.program.time;
    json.Key("time_s").BeginObject().Member("heating", t.heating_s).Member("homing", t.homing_s);
    json.Member("deposition", t.deposition_s).Member("travel", t.travel_s);
    json.Member("platform", t.platform_s).EndObject();
    json.Key("slivers_detail").BeginArray();
    for (const PlacedSliver& s : m.slivers) {
      json.BeginObject().Member("z_mm", s.z_mm).Member("region", s.region);
      json.Member("area_mm2", s.sliver.area_mm2).Member("x_mm", s.sliver.centroid_mm.x);
      json.Member("y_mm", s.sliver.centroid_mm.y).Member("width_mm", s.sliver.width_mm);
      json.EndObject();
    }
    json.EndArray();
    json.EndObject();
  }
  json.EndArray();
  if (std::optional<MethodComparison> c = CompareMethods(result)) {
    json.Key("comparison").BeginObject();
    json.Key("time_pct_of_uniform").BeginArray();
    for (double v : c->time_pct) json.Number(v);
    json.EndArray().Key("area_passes_pct_of_uniform").BeginArray();
    for (double v : c->area_pct) json.Number(v);
    json.EndArray();
    json.Member("local_saves_time_points", c->time_points);
    json.Member("local_saves_area_points", c->area_points);
    if (c->split) {
      json.Key("local_split").BeginObject();
      json.Member("time_pct_of_uniform", c->split->time_pct);
      json.Member("area_passes_pct_of_uniform", c->split->area_pct);
      json.Member("saves_time_points_over_conventional", c->split->time_points_conventional);
      json.Member("saves_area_points_over_conventional", c->split->area_points_conventional);
      json.Member("saves_time_points_over_local", c->split->time_points_local);
      json.Member("saves_area_points_over_local", c->split->area_points_local).EndObject();
    }
    json.EndObject();
  }
  json.EndObject();
}

}  // namespace fdm::pipeline
