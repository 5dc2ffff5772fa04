#include "fdm/calibdb/thickness_steps.h"

#include <algorithm>
#include <cmath>

namespace fdm::calibdb {
namespace {

constexpr int kSamples = 33;  // flows sampled across the common range, ends included

double Step(const FlowCurve& lo, const FlowCurve& hi, Length boundary, double q) {
  return hi.WidthAtThicknessMm(boundary, q) - lo.WidthAtThicknessMm(boundary, q);
}

}  // namespace

std::vector<ThicknessStep> ThicknessSteps(const std::vector<FlowCurve>& curves) {
  std::vector<ThicknessStep> out;
  for (size_t i = 0; i + 1 < curves.size(); ++i) {
    const FlowCurve& lo = curves[i];
    const FlowCurve& hi = curves[i + 1];
    ThicknessStep s;
    s.lower = lo.thickness();
    s.upper = hi.thickness();
    s.boundary = Length::Mm(std::sqrt(s.lower.mm() * s.upper.mm()));
    s.min_flow_mm3_per_s = std::max(lo.min_flow_mm3_per_s(), hi.min_flow_mm3_per_s());
    s.max_flow_mm3_per_s = std::min(lo.max_flow_mm3_per_s(), hi.max_flow_mm3_per_s());
    s.common_flow = s.max_flow_mm3_per_s >= s.min_flow_mm3_per_s;
    if (s.common_flow) {
      s.mid_flow_mm3_per_s = std::sqrt(s.min_flow_mm3_per_s * s.max_flow_mm3_per_s);
      s.step_at_mid = Length::Mm(Step(lo, hi, s.boundary, s.mid_flow_mm3_per_s));
      double worst = 0.0;
      const double ratio = s.max_flow_mm3_per_s / s.min_flow_mm3_per_s;
      for (int k = 0; k < kSamples; ++k) {
        const double q = s.min_flow_mm3_per_s * std::pow(ratio, k / (kSamples - 1.0));
        worst = std::max(worst, std::fabs(Step(lo, hi, s.boundary, q)));
      }
      s.max_abs_step = Length::Mm(worst);
    }
    out.push_back(s);
  }
  return out;
}

}  // namespace fdm::calibdb
