#include "fdm/calibdb/fitting.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>

namespace fdm::calibdb {
namespace {

struct Group {
  double h_mm = 0.0;
  std::vector<const FitPoint*> points;
  double q_min = 0.0, q_max = 0.0;
  int distinct_flows = 0;
};

Status CheckPoints(const std::vector<FitPoint>& points, const FitOptions& options) {
  if (!(options.head_speed_mm_per_s > 0) || !std::isfinite(options.head_speed_mm_per_s)) {
    return Status::InvalidArgument("fitting needs a positive head speed");
  }
  if (points.empty()) return Status::InvalidArgument("there are no measurements to fit");
  for (size_t i = 0; i < points.size(); ++i) {
    const FitPoint& p = points[i];
    const double h = p.thickness.mm(), w = p.width.mm(), q = p.flow_mm3_per_s;
    if (!std::isfinite(h) || !std::isfinite(w) || !std::isfinite(q) || h <= 0 || w <= 0 || q <= 0) {
      return Status::InvalidArgument("measurement " + std::to_string(i + 1) +
                                     " needs a positive thickness, flow rate and width");
    }
  }
  return Status::Ok();
}

// Groups points by layer thickness, thinnest first.
std::vector<Group> GroupByThickness(const std::vector<FitPoint>& points) {
  std::vector<const FitPoint*> sorted;
  for (const FitPoint& p : points) sorted.push_back(&p);
  std::stable_sort(sorted.begin(), sorted.end(), [](const FitPoint* a, const FitPoint* b) {
    return a->thickness.mm() < b->thickness.mm();
  });
  std::vector<Group> groups;
  for (const FitPoint* p : sorted) {
    if (groups.empty() ||
        p->thickness.mm() - groups.back().points.front()->thickness.mm() > kSameThicknessMm) {
      groups.emplace_back();
    }
    groups.back().points.push_back(p);
  }
  for (Group& g : groups) {
    double sum = 0.0;
    std::vector<double> flows;
    for (const FitPoint* p : g.points) {
      sum += p->thickness.mm();
      flows.push_back(p->flow_mm3_per_s);
    }
    g.h_mm = sum / static_cast<double>(g.points.size());
    std::sort(flows.begin(), flows.end());
    g.q_min = flows.front();
    g.q_max = flows.back();
    g.distinct_flows = 1;
    for (size_t i = 1; i < flows.size(); ++i) {
      // Flows within a part in a million are the same setting.
      if (flows[i] > flows[i - 1] * (1 + 1e-6)) ++g.distinct_flows;
    }
  }
  return groups;
}

std::string LayerName(double h_mm) { return "layer " + DescribeLength(Length::Mm(h_mm)); }

// Least squares with column scaling; InvalidArgument when the columns are dependent.
Result<Eigen::VectorXd> Solve(Eigen::MatrixXd a, const Eigen::VectorXd& b,
                              const std::string& what) {
  Eigen::VectorXd scale = a.colwise().norm().transpose();
  for (Eigen::Index j = 0; j < scale.size(); ++j) {
    if (scale(j) == 0) scale(j) = 1;
    a.col(j) /= scale(j);
  }
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(a);
  qr.setThreshold(1e-10);
  if (qr.rank() < a.cols()) {
    return Status::InvalidArgument(what + ": the measurements do not determine the " +
                                   std::to_string(a.cols()) +
                                   " coefficients (measure more distinct flow rates)");
  }
  Eigen::VectorXd x = qr.solve(b);
  return Eigen::VectorXd(x.cwiseQuotient(scale));
}

void AddResidual(const FlowCurve& curve, const Group& g, FittedCurves& out, double& sum_sq) {
  CurveResidual r;
  r.thickness = Length::Mm(g.h_mm);
  double sq = 0.0;
  for (const FitPoint* p : g.points) {
    const double e = p->width.mm() - curve.WidthAtThicknessMm(p->thickness, p->flow_mm3_per_s);
    sq += e * e;
    r.max_abs_mm = std::max(r.max_abs_mm, std::fabs(e));
  }
  r.points = static_cast<int>(g.points.size());
  r.rms_mm = std::sqrt(sq / r.points);
  sum_sq += sq;
  out.residuals.push_back(r);
}

Result<FittedCurves> FitContinuous(const std::vector<Group>& groups, const FitOptions& options,
                                   int n) {
  const double v = options.head_speed_mm_per_s;
  const bool one_thickness = groups.size() == 1;
  const int params = one_thickness ? 2 : 4;
  for (const Group& g : groups) {
    if (g.distinct_flows < 2) {
      return Status::InvalidArgument(LayerName(g.h_mm) + " has " +
                                     std::to_string(g.distinct_flows) +
                                     " flow rate; its valid range needs at least 2 different ones");
    }
  }
  if (n < params + 1) {
    return Status::InvalidArgument("the continuous model over " + std::to_string(groups.size()) +
                                   " thickness(es) needs at least " + std::to_string(params + 1) +
                                   " measurements, there are " + std::to_string(n));
  }
  constexpr double kStadium = 1.0 - std::numbers::pi / 4.0;
  Eigen::MatrixXd a(n, params);
  Eigen::VectorXd b(n);
  int row = 0;
  for (const Group& g : groups) {
    for (const FitPoint* p : g.points) {
      const double h = p->thickness.mm(), q = p->flow_mm3_per_s;
      a(row, 0) = q / (h * v);
      a(row, 1) = 1.0;
      b(row) = p->width.mm();
      if (one_thickness) {
        b(row) -= kStadium * h;
      } else {
        a(row, 2) = q / v;
        a(row, 3) = h;
      }
      ++row;
    }
  }
  FDM_ASSIGN_OR_RETURN(Eigen::VectorXd x, Solve(a, b, "continuous fit"));
  ContinuousCoefficients k;
  k.k0 = (x)(0);
  k.c0_mm = (x)(1);
  k.k1_per_mm = one_thickness ? 0.0 : (x)(2);
  k.c1 = one_thickness ? kStadium : (x)(3);

  FittedCurves out;
  out.model = FlowModelKind::kContinuous;
  double sum_sq = 0.0;
  for (const Group& g : groups) {
    // The range is what the surface predicts over the flows measured at this thickness.
    auto width = [&](double q) {
      return q / (g.h_mm * v) * (k.k0 + k.k1_per_mm * g.h_mm) + k.c0_mm + k.c1 * g.h_mm;
    };
    const double w_lo = width(g.q_min), w_hi = width(g.q_max);
    Result<FlowCurve> curve =
        FlowCurve::Continuous(Length::Mm(g.h_mm), v, k, Length::Mm(w_lo), Length::Mm(w_hi));
    if (!curve) return curve.error().WithContext("continuous fit");
    AddResidual(*curve, g, out, sum_sq);
    out.curves.push_back(std::move(*curve));
  }
  out.points = n;
  out.rms_mm = std::sqrt(sum_sq / n);
  return out;
}

Result<FlowCurve> FitPiecewiseGroup(const Group& g, const FitOptions& options) {
  const int s = options.segments;
  const int n = static_cast<int>(g.points.size());
  if (g.distinct_flows < s + 1 || n < s + 2) {
    return Status::InvalidArgument(
        LayerName(g.h_mm) + " has " + std::to_string(n) + " measurements at " +
        std::to_string(g.distinct_flows) + " flow rates; a " + std::to_string(s) +
        "-segment curve needs at least " + std::to_string(s + 2) + " measurements at " +
        std::to_string(s + 1) + " different flow rates");
  }
  // Interior knots at quantiles of the distinct log flows.
  std::vector<double> lq;
  for (const FitPoint* p : g.points) lq.push_back(std::log(p->flow_mm3_per_s));
  std::sort(lq.begin(), lq.end());
  lq.erase(
      std::unique(lq.begin(), lq.end(), [](double x, double y) { return std::fabs(x - y) < 1e-6; }),
      lq.end());
  std::vector<double> knots_lq = {lq.front()};
  for (int j = 1; j < s; ++j) {
    const double pos = static_cast<double>(j) * static_cast<double>(lq.size() - 1) / s;
    const size_t i = static_cast<size_t>(pos);
    const double frac = pos - static_cast<double>(i);
    knots_lq.push_back(i + 1 < lq.size() ? lq[i] + frac * (lq[i + 1] - lq[i]) : lq[i]);
  }
  knots_lq.push_back(lq.back());

  Eigen::MatrixXd a(n, s + 1);
  Eigen::VectorXd b(n);
  for (int r = 0; r < n; ++r) {
    const double x = std::log(g.points[r]->flow_mm3_per_s);
    a(r, 0) = 1.0;
    a(r, 1) = x;
    for (int j = 1; j < s; ++j) a(r, j + 1) = std::max(0.0, x - knots_lq[j]);
    b(r) = g.points[r]->width.mm();
  }
  FDM_ASSIGN_OR_RETURN(Eigen::VectorXd c, Solve(a, b, LayerName(g.h_mm)));
  auto eval = [&](double x) {
    double w = (c)(0) + (c)(1) * x;
    for (int j = 1; j < s; ++j) w += (c)(j + 1) * std::max(0.0, x - knots_lq[j]);
    return w;
  };
  std::vector<FlowKnot> knots;
  for (double x : knots_lq) knots.push_back({std::exp(x), eval(x)});
  for (size_t k = 1; k < knots.size(); ++k) {
    if (!(knots[k].width_mm > knots[k - 1].width_mm)) {
      return Status::InvalidArgument(LayerName(g.h_mm) +
                                     ": the fitted curve does not rise between " +
                                     DescribeFlow(knots[k - 1].flow_mm3_per_s) + " and " +
                                     DescribeFlow(knots[k].flow_mm3_per_s) +
                                     " (the measurements are too noisy for this many segments)");
    }
  }
  if (!(knots.front().width_mm > 0)) {
    return Status::InvalidArgument(LayerName(g.h_mm) +
                                   ": the fitted curve predicts a width that is not positive");
  }
  const Length lo = Length::Mm(knots.front().width_mm), hi = Length::Mm(knots.back().width_mm);
  return FlowCurve::PiecewiseLog(Length::Mm(g.h_mm), options.head_speed_mm_per_s, std::move(knots),
                                 lo, hi);
}

Result<FittedCurves> FitPiecewise(const std::vector<Group>& groups, const FitOptions& options,
                                  int n) {
  if (options.segments < 1 || options.segments > 8) {
    return Status::InvalidArgument("segments must be 1 to 8, not " +
                                   std::to_string(options.segments));
  }
  FittedCurves out;
  out.model = FlowModelKind::kPiecewiseLog;
  double sum_sq = 0.0;
  for (const Group& g : groups) {
    FDM_ASSIGN_OR_RETURN(FlowCurve curve, FitPiecewiseGroup(g, options));
    AddResidual(curve, g, out, sum_sq);
    out.curves.push_back(std::move(curve));
  }
  out.points = n;
  out.rms_mm = std::sqrt(sum_sq / n);
  return out;
}

}  // namespace

Result<FittedCurves> FitFlowCurves(const std::vector<FitPoint>& points, const FitOptions& options) {
  FDM_RETURN_IF_ERROR(CheckPoints(points, options));
  const std::vector<Group> groups = GroupByThickness(points);
  const int n = static_cast<int>(points.size());
  if (options.model == FlowModelKind::kContinuous) return FitContinuous(groups, options, n);
  return FitPiecewise(groups, options, n);
}

}  // namespace fdm::calibdb
