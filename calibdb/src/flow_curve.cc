#include "fdm/calibdb/flow_curve.h"

#include <fmt/format.h>
#include <algorithm>
#include <cmath>

namespace fdm::calibdb {
namespace {

// Requests this close to a range end (relative) are taken as the end, so that round trips at
// the ends of a range do not fail on the last bit.
constexpr double kEdgeTolerance = 1e-9;

bool Finite(double x) { return std::isfinite(x); }

bool WithinRange(double x, double lo, double hi, double& clamped) {
  const double slack = kEdgeTolerance * std::max({1.0, std::fabs(lo), std::fabs(hi)});
  if (!(x >= lo - slack && x <= hi + slack)) return false;
  clamped = std::clamp(x, lo, hi);
  return true;
}

std::string CurveName(double h_mm) {
  return "the curve for " + DescribeLength(Length::Mm(h_mm)) + " layers";
}

}  // namespace

std::string DescribeLength(Length length) {
  return fmt::format("{:.4f}in ({:.4f}mm)", length.in(), length.mm());
}

std::string DescribeFlow(double flow_mm3_per_s) {
  return fmt::format("{:.4g}mm3/s", flow_mm3_per_s);
}

std::string_view FlowModelKindName(FlowModelKind kind) {
  return kind == FlowModelKind::kPiecewiseLog ? "piecewise_log" : "continuous";
}

Result<FlowModelKind> ParseFlowModelKind(std::string_view text) {
  if (text == "piecewise_log" || text == "piecewise") return FlowModelKind::kPiecewiseLog;
  if (text == "continuous") return FlowModelKind::kContinuous;
  return Status::InvalidArgument("unknown flow model '" + std::string(text) +
                                 "' (use continuous or piecewise_log)");
}

Result<FlowCurve> FlowCurve::PiecewiseLog(Length thickness, double head_speed_mm_per_s,
                                          std::vector<FlowKnot> knots, Length min_width,
                                          Length max_width) {
  FlowCurve c;
  c.kind_ = FlowModelKind::kPiecewiseLog;
  c.h_mm_ = thickness.mm();
  c.v_ = head_speed_mm_per_s;
  if (knots.size() < 2) {
    return Status::InvalidArgument(CurveName(c.h_mm_) + " needs at least two knots, has " +
                                   std::to_string(knots.size()));
  }
  for (size_t k = 0; k < knots.size(); ++k) {
    const FlowKnot& n = knots[k];
    if (!Finite(n.flow_mm3_per_s) || !Finite(n.width_mm) || n.flow_mm3_per_s <= 0 ||
        n.width_mm <= 0) {
      return Status::InvalidArgument(CurveName(c.h_mm_) + ": knot " + std::to_string(k + 1) +
                                     " needs a positive flow and width");
    }
    if (k > 0 &&
        !(n.flow_mm3_per_s > knots[k - 1].flow_mm3_per_s && n.width_mm > knots[k - 1].width_mm)) {
      return Status::InvalidArgument(
          CurveName(c.h_mm_) + ": knots " + std::to_string(k) + " and " + std::to_string(k + 1) +
          " do not rise in both flow and width, so the curve could not be inverted");
    }
    c.log_q_.push_back(std::log(n.flow_mm3_per_s));
  }
  c.knots_ = std::move(knots);
  FDM_RETURN_IF_ERROR(c.Finish(min_width, max_width));
  return c;
}

Result<FlowCurve> FlowCurve::Continuous(Length thickness, double head_speed_mm_per_s,
                                        const ContinuousCoefficients& coefficients,
                                        Length min_width, Length max_width) {
  FlowCurve c;
  c.kind_ = FlowModelKind::kContinuous;
  c.h_mm_ = thickness.mm();
  c.v_ = head_speed_mm_per_s;
  c.coef_ = coefficients;
  const ContinuousCoefficients& k = coefficients;
  if (!Finite(k.k0) || !Finite(k.k1_per_mm) || !Finite(k.c0_mm) || !Finite(k.c1)) {
    return Status::InvalidArgument(CurveName(c.h_mm_) + ": coefficients must be finite");
  }
  if (!(k.k0 + k.k1_per_mm * c.h_mm_ > 0)) {
    return Status::InvalidArgument(CurveName(c.h_mm_) +
                                   ": the width would not rise with flow (k0 + k1 h <= 0)");
  }
  FDM_RETURN_IF_ERROR(c.Finish(min_width, max_width));
  return c;
}

Status FlowCurve::Finish(Length min_width, Length max_width) {
  if (!Finite(h_mm_) || h_mm_ <= 0) {
    return Status::InvalidArgument("a flow curve needs a positive layer thickness");
  }
  if (!Finite(v_) || v_ <= 0) {
    return Status::InvalidArgument(CurveName(h_mm_) + " needs a positive head speed");
  }
  w_min_ = min_width.mm();
  w_max_ = max_width.mm();
  if (!Finite(w_min_) || !Finite(w_max_) || w_min_ <= 0 || !(w_max_ > w_min_)) {
    return Status::InvalidArgument(CurveName(h_mm_) + ": the width range " +
                                   DescribeLength(min_width) + " to " + DescribeLength(max_width) +
                                   " is empty or not positive");
  }
  if (kind_ == FlowModelKind::kPiecewiseLog) {
    const double lo = knots_.front().width_mm, hi = knots_.back().width_mm;
    const double slack = kEdgeTolerance * std::max(1.0, hi);
    if (w_min_ < lo - slack || w_max_ > hi + slack) {
      return Status::InvalidArgument(
          CurveName(h_mm_) + ": the width range " + DescribeLength(min_width) + " to " +
          DescribeLength(max_width) + " reaches beyond the table's knots (" +
          DescribeLength(Length::Mm(lo)) + " to " + DescribeLength(Length::Mm(hi)) + ")");
    }
  }
  q_min_ = FlowMm3PerS(w_min_);
  q_max_ = FlowMm3PerS(w_max_);
  if (!Finite(q_min_) || !(q_min_ > 0) || !(q_max_ > q_min_)) {
    return Status::InvalidArgument(CurveName(h_mm_) + ": the width " + DescribeLength(min_width) +
                                   " would need a flow rate that is not positive");
  }
  return Status::Ok();
}

double FlowCurve::WidthMm(double q) const {
  if (kind_ == FlowModelKind::kContinuous) {
    const ContinuousCoefficients& k = coef_;
    return q / (h_mm_ * v_) * (k.k0 + k.k1_per_mm * h_mm_) + k.c0_mm + k.c1 * h_mm_;
  }
  const double lq = std::log(q);
  // The segment holding q; beyond the ends the end segments continue.
  size_t s = 0;
  while (s + 2 < knots_.size() && lq > log_q_[s + 1]) ++s;
  const double t = (lq - log_q_[s]) / (log_q_[s + 1] - log_q_[s]);
  return knots_[s].width_mm + t * (knots_[s + 1].width_mm - knots_[s].width_mm);
}

double FlowCurve::FlowMm3PerS(double w) const {
  if (kind_ == FlowModelKind::kContinuous) {
    const ContinuousCoefficients& k = coef_;
    return (w - k.c0_mm - k.c1 * h_mm_) * h_mm_ * v_ / (k.k0 + k.k1_per_mm * h_mm_);
  }
  size_t s = 0;
  while (s + 2 < knots_.size() && w > knots_[s + 1].width_mm) ++s;
  const double t = (w - knots_[s].width_mm) / (knots_[s + 1].width_mm - knots_[s].width_mm);
  return std::exp(log_q_[s] + t * (log_q_[s + 1] - log_q_[s]));
}

Result<double> FlowCurve::FlowRate(Length width) const {
  double w = 0.0;
  if (!WithinRange(width.mm(), w_min_, w_max_, w)) {
    // Enough digits that the width and the bound it passed print differently.
    w = width.mm();
    const double bound = w < w_min_ ? w_min_ : w_max_;
    auto describe = [](double mm, int d) {
      return fmt::format("{:.{}f}in ({:.{}f}mm)", mm / kMillimetresPerInch, d, mm, d);
    };
    int d = 4;
    auto same = [&](double scale) {
      return fmt::format("{:.{}f}", w / scale, d) == fmt::format("{:.{}f}", bound / scale, d);
    };
    while (d < 9 && (same(kMillimetresPerInch) || same(1.0))) ++d;
    return Status::OutOfRange("road width " + describe(w, d) + " is outside the range " +
                              describe(w_min_, d) + " to " + describe(w_max_, d) + " of " +
                              CurveName(h_mm_));
  }
  return std::clamp(FlowMm3PerS(w), q_min_, q_max_);
}

Result<Length> FlowCurve::RoadWidth(double flow_mm3_per_s) const {
  double q = 0.0;
  if (!WithinRange(flow_mm3_per_s, q_min_, q_max_, q)) {
    return Status::OutOfRange(
        "flow rate " + DescribeFlow(flow_mm3_per_s) + " is outside the range " +
        DescribeFlow(q_min_) + " to " + DescribeFlow(q_max_) + " of " + CurveName(h_mm_) +
        " (widths " + DescribeLength(min_width()) + " to " + DescribeLength(max_width()) + ")");
  }
  return Length::Mm(std::clamp(WidthMm(q), w_min_, w_max_));
}

double FlowCurve::WidthAtThicknessMm(Length h, double flow_mm3_per_s) const {
  if (kind_ == FlowModelKind::kContinuous) {
    const ContinuousCoefficients& k = coef_;
    const double hm = h.mm();
    return flow_mm3_per_s / (hm * v_) * (k.k0 + k.k1_per_mm * hm) + k.c0_mm + k.c1 * hm;
  }
  return WidthMm(flow_mm3_per_s) * h_mm_ / h.mm();
}

}  // namespace fdm::calibdb
