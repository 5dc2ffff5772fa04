// StoredFlowModel: the slicer's FlowModel (fdm/slicer/flow_model.h) over a profile's stored
// curves. Load it once from the database (the profile's active fit); every lookup after that is
// in memory, with no SQLite involved, so the road planner can ask it from any thread.
//
// A thickness matches a curve when it is within 0.5 micrometre of the curve's thickness. Requests
// outside a curve's range fail with OutOfRange naming the range; an uncalibrated thickness is
// NotFound naming the calibrated ones. Nothing extrapolates.
//
// Thread-safety: immutable after construction; concurrent const calls are safe.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "fdm/calibdb/database.h"
#include "fdm/calibdb/flow_curve.h"
#include "fdm/slicer/flow_model.h"

namespace fdm::calibdb {

class StoredFlowModel final : public slicer::FlowModel {
 public:
  // A model over `curves` for `profile`. InvalidArgument when there are no curves, two share a
  // thickness, or their head speeds differ.
  static Result<std::unique_ptr<StoredFlowModel>> FromCurves(std::string profile,
                                                             std::vector<FlowCurve> curves);

  std::vector<Length> Thicknesses() const override;
  double HeadSpeedMmPerS() const override { return head_speed_mm_per_s_; }
  Result<slicer::WidthRange> RoadWidthRange(Length thickness) const override;
  Result<double> FlowRate(Length thickness, Length width) const override;
  Result<Length> RoadWidth(Length thickness, double flow_mm3_per_s) const override;

  const std::string& profile() const { return profile_; }
  // The curves, thinnest first.
  const std::vector<FlowCurve>& curves() const { return curves_; }

 private:
  StoredFlowModel() = default;
  // The curve for `thickness`, or NotFound naming the calibrated thicknesses.
  Result<const FlowCurve*> Find(Length thickness) const;

  std::string profile_;
  double head_speed_mm_per_s_ = 0.0;
  std::vector<FlowCurve> curves_;     // sorted by thickness
  std::vector<double> thickness_mm_;  // curves_[i].thickness().mm(), for the search
};

// The model of `profile`'s active fit. NotFound for an unknown profile or one with no active fit.
Result<std::unique_ptr<StoredFlowModel>> LoadFlowModel(CalibrationDb& db,
                                                       const std::string& profile);

}  // namespace fdm::calibdb
