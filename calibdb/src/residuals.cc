#include "fdm/calibdb/residuals.h"

#include <algorithm>
#include <cmath>

#include "fdm/calibdb/calibration_block.h"
#include "fdm/calibdb/fitting.h"

namespace fdm::calibdb {
namespace {

constexpr double kZPerMad = 0.6745;  // the normal distribution's MAD in standard deviations

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const size_t n = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(n), v.end());
  const double hi = v[n];
  if (v.size() % 2 == 1) return hi;
  return 0.5 * (hi + *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(n)));
}

}  // namespace

ResidualReport ComputeResiduals(const std::vector<FlowCurve>& curves,
                                const std::vector<Measurement>& measurements) {
  ResidualReport out;
  std::vector<double> rs;
  for (const Measurement& m : measurements) {
    MeasurementResidual row;
    row.measurement_id = m.id;
    Result<Length> layer = BlockLayerFor(m.thickness);
    row.thickness = layer ? *layer : m.thickness;
    row.flow_mm3_per_s = m.flow_mm3_per_s;
    row.width = m.width;
    for (const FlowCurve& c : curves) {
      if (std::fabs(c.thickness().mm() - row.thickness.mm()) > kSameThicknessMm) continue;
      row.fitted = true;
      row.predicted = Length::Mm(c.WidthAtThicknessMm(row.thickness, m.flow_mm3_per_s));
      row.residual = Length::Mm(m.width.mm() - row.predicted.mm());
      rs.push_back(row.residual.mm());
      break;
    }
    out.rows.push_back(row);
  }
  const double median = Median(rs);
  std::vector<double> dev;
  for (double r : rs) dev.push_back(std::fabs(r - median));
  const double mad = std::max(Median(dev), kMinMadMm);
  out.median = Length::Mm(median);
  out.mad = Length::Mm(mad);
  out.bound = Length::Mm(kOutlierZ * mad / kZPerMad);
  for (MeasurementResidual& row : out.rows) {
    if (!row.fitted) continue;
    row.z = kZPerMad * (row.residual.mm() - median) / mad;
    row.flagged = std::fabs(row.z) > kOutlierZ;
    if (row.flagged) out.flagged_ids.push_back(row.measurement_id);
  }
  return out;
}

}  // namespace fdm::calibdb
