// FlowModel: what the road planner asks of a material/nozzle profile: the volumetric flow rate
// that lays a road of a given width at a given layer thickness, and the inverse. The slicer only
// sees this interface; calibdb implements it over the calibrated flow curves kept in SQLite, so
// the slicer never depends on SQLite.
//
// Every answer is checked against the valid range of the curve it comes from: a request outside
// it fails with OutOfRange and a message naming the range. Nothing extrapolates silently.
//
// Thread-safety: implementations must allow concurrent const calls.
#pragma once

#include <vector>

#include "fdm/common/result.h"
#include "fdm/common/units.h"

namespace fdm::slicer {

// The road widths a curve was fitted over, at one layer thickness.
struct WidthRange {
  Length min;
  Length max;
};

class FlowModel {
 public:
  virtual ~FlowModel() = default;

  // The layer thicknesses this profile has curves for, thinnest first.
  virtual std::vector<Length> Thicknesses() const = 0;

  // The head speed the flow rates assume, in millimetres per second.
  virtual double HeadSpeedMmPerS() const = 0;

  // The widths the curve for `thickness` is valid over. NotFound for an uncalibrated thickness.
  virtual Result<WidthRange> RoadWidthRange(Length thickness) const = 0;

  // The volumetric flow rate, in cubic millimetres per second, that lays a road of `width` at
  // layer `thickness`. NotFound for an uncalibrated thickness, OutOfRange outside the curve.
  virtual Result<double> FlowRate(Length thickness, Length width) const = 0;

  // The road width that `flow_mm3_per_s` lays at layer `thickness` (the inverse of FlowRate).
  virtual Result<Length> RoadWidth(Length thickness, double flow_mm3_per_s) const = 0;
};

}  // namespace fdm::slicer
