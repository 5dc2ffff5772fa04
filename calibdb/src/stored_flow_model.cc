#include "fdm/calibdb/stored_flow_model.h"

#include <algorithm>
#include <cmath>

#include "fdm/calibdb/fitting.h"

namespace fdm::calibdb {

Result<std::unique_ptr<StoredFlowModel>> StoredFlowModel::FromCurves(
    std::string profile, std::vector<FlowCurve> curves) {
  if (curves.empty()) {
    return Status::InvalidArgument("profile '" + profile + "': a flow model needs curves");
  }
  std::sort(curves.begin(), curves.end(), [](const FlowCurve& a, const FlowCurve& b) {
    return a.thickness().mm() < b.thickness().mm();
  });
  std::unique_ptr<StoredFlowModel> m(new StoredFlowModel());
  m->profile_ = std::move(profile);
  m->head_speed_mm_per_s_ = curves.front().head_speed_mm_per_s();
  for (size_t i = 0; i < curves.size(); ++i) {
    if (i > 0 && curves[i].thickness().mm() - curves[i - 1].thickness().mm() <= kSameThicknessMm) {
      return Status::InvalidArgument("profile '" + m->profile_ + "': two curves for " +
                                     DescribeLength(curves[i].thickness()));
    }
    if (curves[i].head_speed_mm_per_s() != m->head_speed_mm_per_s_) {
      return Status::InvalidArgument("profile '" + m->profile_ +
                                     "': the curves assume different head speeds");
    }
    m->thickness_mm_.push_back(curves[i].thickness().mm());
  }
  m->curves_ = std::move(curves);
  return m;
}

std::vector<Length> StoredFlowModel::Thicknesses() const {
  std::vector<Length> out;
  for (const FlowCurve& c : curves_) out.push_back(c.thickness());
  return out;
}

Result<const FlowCurve*> StoredFlowModel::Find(Length thickness) const {
  const double h = thickness.mm();
  // The first curve not thinner than h - tolerance; a handful of curves, so this is a few
  // comparisons.
  auto it = std::lower_bound(thickness_mm_.begin(), thickness_mm_.end(), h - kSameThicknessMm);
  if (it != thickness_mm_.end() && std::fabs(*it - h) <= kSameThicknessMm) {
    return &curves_[static_cast<size_t>(it - thickness_mm_.begin())];
  }
  std::string known;
  for (const FlowCurve& c : curves_) {
    known += known.empty() ? "" : ", ";
    known += DescribeLength(c.thickness());
  }
  return Status::NotFound("profile '" + profile_ + "' has no flow curve for layer thickness " +
                          DescribeLength(thickness) + " (calibrated: " + known + ")");
}

Result<slicer::WidthRange> StoredFlowModel::RoadWidthRange(Length thickness) const {
  FDM_ASSIGN_OR_RETURN(const FlowCurve* c, Find(thickness));
  return slicer::WidthRange{c->min_width(), c->max_width()};
}

Result<double> StoredFlowModel::FlowRate(Length thickness, Length width) const {
  FDM_ASSIGN_OR_RETURN(const FlowCurve* c, Find(thickness));
  return c->FlowRate(width);
}

Result<Length> StoredFlowModel::RoadWidth(Length thickness, double flow_mm3_per_s) const {
  FDM_ASSIGN_OR_RETURN(const FlowCurve* c, Find(thickness));
  return c->RoadWidth(flow_mm3_per_s);
}

Result<std::unique_ptr<StoredFlowModel>> LoadFlowModel(CalibrationDb& db,
                                                       const std::string& profile) {
  FDM_ASSIGN_OR_RETURN(FitRecord fit, db.ActiveFit(profile));
  std::vector<FlowCurve> curves;
  for (StoredCurve& c : fit.curves) curves.push_back(std::move(c.curve));
  return StoredFlowModel::FromCurves(profile, std::move(curves));
}

}  // namespace fdm::calibdb
