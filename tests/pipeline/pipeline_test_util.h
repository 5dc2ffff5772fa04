// Helpers shared by the pipeline tests: the default calibrated flow model and profile, machine
// z steps of roads made by the roads library, and a parser for the G-code the pipeline writes.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "../roads/roads_test_util.h"
#include "fdm/calibdb/defaults.h"
#include "fdm/pipeline/build_profile.h"
#include "fdm/pipeline/pipeline.h"
#include "fdm/pipeline/step_roads.h"
#include "fdm/roads/layer_roads.h"
#include "fdm/roads/road_checks.h"
#include "fdm/roads/road_order.h"

namespace fdm::pipeline::testing {

using roads::testing::DefaultModel;
using roads::testing::Rectangle;

inline BuildProfile DefaultProfile() {
  BuildProfile p;
  p.name = calibdb::kDefaultProfileName;
  p.machine = "fdm1600 (Stratasys FDM 1600)";
  p.calibration = calibdb::kDefaultFitUid;
  return p;
}

// One group of roads for `contours` at `thickness_in`, ordered from `start`.
inline RoadGroup Group(const std::vector<slicer::Contour>& contours, double thickness_in,
                       const slicer::FlowModel& model, int layer, roads::GridPoint start = {}) {
  RoadGroup g;
  g.thickness_mm = thickness_in * 25.4;
  Result<roads::LayerRoads> l =
      roads::PlanLayerRoads(contours, Length::In(thickness_in), model, roads::RoadOptions{}, layer);
  EXPECT_TRUE(l.has_value()) << l.error().ToString();
  if (!l) return g;
  const roads::LayerRoads* layers[] = {&*l};
  g.ordered = roads::OrderRoads(layers, start);
  return g;
}

// One layer's roads as laid, gathered back for the checks.
inline roads::LayerRoads LayerOf(const RoadGroup& g, size_t layer) {
  roads::LayerRoads l;
  l.thickness_mm = g.thickness_mm;
  l.sliver_area_mm2 = g.sliver_area_mm2.at(layer);
  l.islands.emplace_back();
  for (const roads::LaidRoad& r : g.ordered.roads) {
    if (r.layer == layer) l.islands.back().roads.push_back(r.road);
  }
  return l;
}

// Checks every layer's roads of `m` as road_checks.h states them (inside the region, covering it,
// perimeters not overlapping) and that every road's flow is the model's answer for its group's
// thickness; returns the number of layers checked.
inline size_t ExpectEveryLayersRoadsHold(const MethodResult& m, const slicer::FlowModel& model) {
  size_t layers = 0;
  for (const StepRoads& step : m.steps) {
    for (const RoadGroup& g : step.groups) {
      for (size_t i = 0; i < g.layers.size(); ++i) {
        const slicer::Layer& layer = m.plan.regions[g.layers[i].region].layers[g.layers[i].layer];
        const roads::LayerRoads l = LayerOf(g, i);
        const roads::RoadCheck c = roads::CheckLayerRoads(layer.contours, l);
        SCOPED_TRACE(::testing::Message()
                     << "z " << step.z_mm << " mm, region " << g.layers[i].region << ": uncovered "
                     << c.uncovered_mm2 << " of " << c.area_mm2);
        EXPECT_LE(c.outside_mm2, 1e-3 * c.boundary_mm);
        EXPECT_LE(c.uncovered_mm2, roads::CoverageBoundMm2(l, c));
        EXPECT_LE(c.perimeter_overlap_mm2, 1e-3 * c.boundary_mm);
        EXPECT_LE(c.overlap_mm2, roads::OverlapBoundMm2(l, c));
        for (const roads::Island& island : l.islands) {
          for (const roads::Road& road : island.roads) {
            Result<double> q =
                model.FlowRate(Length::Mm(g.thickness_mm), Length::Mm(road.width_mm));
            if (!q) {
              ADD_FAILURE() << q.error().ToString();
              continue;
            }
            EXPECT_DOUBLE_EQ(road.flow_mm3_per_s, *q);
          }
        }
        ++layers;
      }
    }
  }
  return layers;
}

// What a G-code file says, as a simple reader sees it.
struct ParsedGcode {
  double total_e = 0.0;
  std::vector<double> z_changes;  // G1 Z values, in order
  int layer_comments = 0;
  int height_comments = 0;
  bool millimetres = false, absolute = false, relative_e = false;
  std::vector<std::string> errors;
};

inline ParsedGcode ParseGcode(const std::string& text) {
  ParsedGcode g;
  std::istringstream in(text);
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.rfind(";LAYER:", 0) == 0) ++g.layer_comments;
    if (line.rfind(";HEIGHT:", 0) == 0) ++g.height_comments;
    const std::string code = line.substr(0, line.find(';'));
    if (code.empty()) continue;
    std::istringstream words(code);
    std::string word;
    words >> word;
    if (word == "G21") g.millimetres = true;
    if (word == "G90") g.absolute = true;
    if (word == "M83") g.relative_e = true;
    if (word != "G0" && word != "G1") continue;
    while (words >> word) {
      char* end = nullptr;
      const double v = std::strtod(word.c_str() + 1, &end);
      if (word.size() < 2 || *end != '\0' || !std::isfinite(v)) {
        g.errors.push_back("line " + std::to_string(n) + ": '" + word + "'");
        continue;
      }
      if (word[0] == 'E') g.total_e += v;
      if (word[0] == 'Z') g.z_changes.push_back(v);
    }
  }
  return g;
}

}  // namespace fdm::pipeline::testing
