#include "fdm/calibdb/defaults.h"

#include <algorithm>
#include <cassert>
#include <numbers>

#include "fdm/calibdb/calibration_block.h"

namespace fdm::calibdb {
namespace {

constexpr double kHeadSpeedInPerS = 0.8;
constexpr double kMinRoadIn = 0.012, kMaxRoadIn = 0.040;  // vendor, P400 with the T12 tip
constexpr double kMinLayerIn = 0.004, kMaxLayerIn = 0.016;

}  // namespace

Machine DefaultMachine() {
  Machine m;
  m.name = "fdm1600";
  m.model = "Stratasys FDM 1600";
  m.envelope_x = m.envelope_y = m.envelope_z = Length::In(10.0);
  m.max_liquefier_c = 300.0;
  m.max_chamber_c = 70.0;
  return m;
}

Material DefaultMaterial() {
  Material m;
  m.name = "p400-abs";
  m.description = "Stratasys P400 ABS";
  return m;
}

Nozzle DefaultNozzle() {
  Nozzle n;
  n.name = "t12";
  n.tip_diameter = Length::In(0.012);
  n.min_layer = Length::In(kMinLayerIn);
  n.max_layer = Length::In(kMaxLayerIn);
  n.min_road_width = Length::In(kMinRoadIn);
  n.max_road_width = Length::In(kMaxRoadIn);
  return n;
}

ProfileSpec DefaultProfileSpec() {
  ProfileSpec p;
  p.name = kDefaultProfileName;
  p.machine = DefaultMachine().name;
  p.material = DefaultMaterial().name;
  p.nozzle = DefaultNozzle().name;
  p.liquefier_c = 270.0;
  p.chamber_c = 70.0;
  p.head_speed_mm_per_s = Length::In(kHeadSpeedInPerS).mm();
  p.style = BuildStyle::kRaster;
  return p;
}

ContinuousCoefficients StadiumCoefficients() {
  ContinuousCoefficients k;
  k.k0 = 1.0;
  k.c1 = 1.0 - std::numbers::pi / 4.0;
  return k;
}

std::vector<FlowCurve> DefaultCurves() {
  std::vector<FlowCurve> curves;
  const double v = DefaultProfileSpec().head_speed_mm_per_s;
  for (Length h : CalibrationBlockThicknesses()) {
    const Length lo = Length::In(std::max(kMinRoadIn, h.in()));
    Result<FlowCurve> c =
        FlowCurve::Continuous(h, v, StadiumCoefficients(), lo, Length::In(kMaxRoadIn));
    assert(c && "the default curves are valid by construction");
    curves.push_back(std::move(*c));
  }
  return curves;
}

}  // namespace fdm::calibdb
