// FlowCurve: road width as a function of volumetric flow rate at one layer thickness, with its
// inverse, valid over a stated width range and nothing outside it. Two models:
//
//   piecewise_log  the vendor's form (QuickSlice tables): knots (Q_k, w_k), and between knots
//                  w = w_k + (w_k+1 - w_k) ln(Q / Q_k) / ln(Q_k+1 / Q_k). Legacy tables are
//                  entered as knots. Each thickness is a curve of its own.
//   continuous     one surface over all thicknesses, built on volume conservation (a road of
//                  height h and width w laid at head speed v carries Q = w h v) with a fitted
//                  correction:  w(h, Q) = (Q / (h v)) (k0 + k1 h) + c0 + c1 h.
//                  The curves of one fit share the coefficients, so neighbouring thicknesses
//                  join without a step.
//
// Every curve is strictly increasing over its range (checked when it is made), so the inverse
// exists and is monotone. Lengths are millimetres inside, flows mm^3/s, speeds mm/s.
//
// Thread-safety: immutable after construction; concurrent const calls are safe.
#pragma once

#include <string_view>
#include <vector>

#include "fdm/common/result.h"
#include "fdm/common/units.h"

namespace fdm::calibdb {

enum class FlowModelKind { kPiecewiseLog, kContinuous };

// "piecewise_log" / "continuous".
std::string_view FlowModelKindName(FlowModelKind kind);
// Also accepts "piecewise". InvalidArgument naming the allowed values.
Result<FlowModelKind> ParseFlowModelKind(std::string_view text);

// One point of a piecewise logarithmic table.
struct FlowKnot {
  double flow_mm3_per_s = 0.0;
  double width_mm = 0.0;
  friend bool operator==(const FlowKnot&, const FlowKnot&) = default;
};

// w(h, Q) = (Q / (h v)) (k0 + k1 h) + c0 + c1 h. Pure volume conservation of a rectangular road
// is k0 = 1 and the rest 0; a road with round sides (a "stadium": a rectangle of width w - h
// with half-discs at its ends) is k0 = 1, c1 = 1 - pi/4.
struct ContinuousCoefficients {
  double k0 = 1.0;
  double k1_per_mm = 0.0;
  double c0_mm = 0.0;
  double c1 = 0.0;
  friend bool operator==(const ContinuousCoefficients&, const ContinuousCoefficients&) = default;
};

class FlowCurve {
 public:
  // A piecewise logarithmic curve. REQUIRES nothing: InvalidArgument unless the thickness, head
  // speed and knots are positive and finite, there are at least two knots with flows and widths
  // both strictly increasing, and [min_width, max_width] is a non-empty part of the knots' span.
  static Result<FlowCurve> PiecewiseLog(Length thickness, double head_speed_mm_per_s,
                                        std::vector<FlowKnot> knots, Length min_width,
                                        Length max_width);
  // A curve of the continuous model at `thickness`. InvalidArgument unless the width rises
  // with flow (k0 + k1 h > 0) and every width of the range needs a positive flow.
  static Result<FlowCurve> Continuous(Length thickness, double head_speed_mm_per_s,
                                      const ContinuousCoefficients& coefficients, Length min_width,
                                      Length max_width);

  FlowModelKind kind() const { return kind_; }
  Length thickness() const { return Length::Mm(h_mm_); }
  double head_speed_mm_per_s() const { return v_; }
  Length min_width() const { return Length::Mm(w_min_); }
  Length max_width() const { return Length::Mm(w_max_); }
  double min_flow_mm3_per_s() const { return q_min_; }
  double max_flow_mm3_per_s() const { return q_max_; }
  // Piecewise curves only (empty for continuous ones).
  const std::vector<FlowKnot>& knots() const { return knots_; }
  // Continuous curves only.
  const ContinuousCoefficients& coefficients() const { return coef_; }

  // The flow that lays `width`. OutOfRange, naming the range, outside [min_width, max_width].
  Result<double> FlowRate(Length width) const;
  // The width `flow` lays. OutOfRange, naming the range, outside the flows of the width range.
  Result<Length> RoadWidth(double flow_mm3_per_s) const;

  // Unchecked evaluation, for fitting and analysis: the model's formula at any flow or width
  // (a piecewise curve continues its end segments). Callers that serve the planner use the
  // checked forms above.
  double WidthMm(double flow_mm3_per_s) const;
  double FlowMm3PerS(double width_mm) const;

  // The width this curve predicts at another layer thickness `h` for the same flow: the
  // continuous model evaluates its surface at h; a piecewise table has no thickness dependence
  // of its own and is carried by volume conservation (w h is constant at equal flow).
  double WidthAtThicknessMm(Length h, double flow_mm3_per_s) const;

 private:
  FlowCurve() = default;
  Status Finish(Length min_width, Length max_width);

  FlowModelKind kind_ = FlowModelKind::kContinuous;
  double h_mm_ = 0.0;
  double v_ = 0.0;
  double w_min_ = 0.0, w_max_ = 0.0;
  double q_min_ = 0.0, q_max_ = 0.0;
  std::vector<FlowKnot> knots_;
  std::vector<double> log_q_;  // ln of each knot's flow
  ContinuousCoefficients coef_;
};

// "0.0050in (0.1270mm)": a length in both units, for messages that may reach either audience.
std::string DescribeLength(Length length);
// "2.340mm3/s".
std::string DescribeFlow(double flow_mm3_per_s);

}  // namespace fdm::calibdb
