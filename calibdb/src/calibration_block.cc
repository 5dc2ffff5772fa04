#include "fdm/calibdb/calibration_block.h"

#include <cmath>

#include <fmt/format.h>

namespace fdm::calibdb {
namespace {

struct BandSpec {
  double thickness_in;
  int layers;
};
// Thesis, section 4.3.2: each band is 0.18 in tall.
constexpr BandSpec kBands[] = {{0.0050, 36}, {0.0075, 24}, {0.0100, 18}, {0.0150, 12}};
constexpr double kBlockEdgeIn = 1.0;

}  // namespace

std::vector<Length> CalibrationBlockThicknesses() {
  std::vector<Length> out;
  for (const BandSpec& b : kBands) out.push_back(Length::In(b.thickness_in));
  return out;
}

Result<Length> BlockLayerFor(Length typed) {
  const std::vector<Length> layers = CalibrationBlockThicknesses();
  const Length* nearest = &layers.front();
  for (const Length& h : layers) {
    if (std::fabs(h.mm() - typed.mm()) < std::fabs(nearest->mm() - typed.mm())) nearest = &h;
  }
  if (std::isfinite(typed.mm()) &&
      std::fabs(nearest->mm() - typed.mm()) <= kBlockLayerToleranceMm) {
    return *nearest;
  }
  return Status::InvalidArgument(fmt::format(
      "layer thickness {:g}mm ({:.5f}in) is not a layer of the calibration block (0.0050, 0.0075, "
      "0.0100 or 0.0150 in, each to within {:g}mm): did you mean {:.4f}mm ({:.4f}in)?",
      typed.mm(), typed.in(), kBlockLayerToleranceMm, nearest->mm(), nearest->in()));
}

std::vector<Length> CalibrationRoadWidths() {
  return {Length::In(0.016), Length::In(0.022), Length::In(0.030)};
}

Length RoadWidthFor(Length thickness, FlowSetting flow) {
  if (flow == FlowSetting::kAdjusted) return Length::In(0.020);
  return thickness.in() < 0.0099 ? Length::In(0.014) : Length::In(0.020);
}

CalibrationBlockPlan MakeCalibrationBlockPlan(const ParameterSet& parameters) {
  CalibrationBlockPlan plan;
  plan.size_x = Length::In(kBlockEdgeIn);
  plan.size_y = Length::In(kBlockEdgeIn);
  plan.parameters = parameters;
  double base_in = 0.0;
  for (const BandSpec& spec : kBands) {
    const int band = static_cast<int>(plan.bands.size());
    const Length thickness = Length::In(spec.thickness_in);
    plan.bands.push_back({thickness, spec.layers, RoadWidthFor(thickness, parameters.flow)});
    for (int k = 1; k <= spec.layers; ++k) {
      // From the band's base and an integer count, so rounding does not accumulate.
      plan.layers.push_back({Length::In(base_in + k * spec.thickness_in), thickness, band});
    }
    base_in += spec.layers * spec.thickness_in;
  }
  plan.size_z = Length::In(base_in);
  return plan;
}

}  // namespace fdm::calibdb
