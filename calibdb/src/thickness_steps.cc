#include "fdm/calibdb/thickness_steps.h"

#include <cmath>

namespace fdm::calibdb {
namespace {

struct Bias {
  int points = 0;
  double mean_mm = 0.0;
};

// The mean residual of the points at `curve`'s thickness.
Bias BiasOf(const FlowCurve& curve, const std::vector<FitPoint>& points) {
  Bias b;
  double sum = 0.0;
  for (const FitPoint& p : points) {
    if (std::fabs(p.thickness.mm() - curve.thickness().mm()) > kSameThicknessMm) continue;
    sum += p.width.mm() - curve.WidthAtThicknessMm(p.thickness, p.flow_mm3_per_s);
    ++b.points;
  }
  if (b.points > 0) b.mean_mm = sum / b.points;
  return b;
}

}  // namespace

std::vector<ThicknessStep> ThicknessSteps(const std::vector<FlowCurve>& curves,
                                          const std::vector<FitPoint>& points) {
  std::vector<ThicknessStep> out;
  for (size_t i = 0; i + 1 < curves.size(); ++i) {
    const Bias lo = BiasOf(curves[i], points);
    const Bias hi = BiasOf(curves[i + 1], points);
    ThicknessStep s;
    s.lower = curves[i].thickness();
    s.upper = curves[i + 1].thickness();
    s.lower_points = lo.points;
    s.upper_points = hi.points;
    s.measured = lo.points > 0 && hi.points > 0;
    if (s.measured) {
      s.lower_bias = Length::Mm(lo.mean_mm);
      s.upper_bias = Length::Mm(hi.mean_mm);
      s.step = Length::Mm(hi.mean_mm - lo.mean_mm);
    }
    out.push_back(s);
  }
  return out;
}

}  // namespace fdm::calibdb
