// The flow-curve plot of fdmctl calib plot and fit --plot: road width against flow, one colour a
// thickness, each curve drawn over its valid range, the measured points on it and the flagged
// outliers marked. SVG, axes labelled with the display unit.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "calib_output.h"

namespace fdm::cli {
namespace {

constexpr double kMm3PerIn3 = kMillimetresPerInch * kMillimetresPerInch * kMillimetresPerInch;
constexpr double kW = 800, kH = 560, kLeft = 90, kRight = 170, kTop = 40, kBottom = 70;
constexpr int kSamples = 64;
constexpr const char* kColours[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728",
                                    "#9467bd", "#8c564b", "#e377c2", "#7f7f7f"};

// Round tick steps: 1, 2 or 5 times a power of ten, about six across [lo, hi].
double TickStep(double lo, double hi) {
  const double raw = (hi - lo) / 6.0;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0}) {
    if (m * p >= raw) return m * p;
  }
  return 10.0 * p;
}

std::string Escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '<') {
      out += "&lt;";
    } else if (c == '>') {
      out += "&gt;";
    } else if (c == '&') {
      out += "&amp;";
    } else {
      out += c;
    }
  }
  return out;
}

}  // namespace

std::string FlowCurvesSvg(const calibdb::FitRecord& fit, const calibdb::ResidualReport& residuals,
                          LengthUnit unit) {
  const bool in = unit == LengthUnit::kInch;
  const double fq = in ? 1.0 / kMm3PerIn3 : 1.0;  // mm^3/s to the display flow unit
  const double fw = 1.0 / MillimetresPer(unit);   // mm to the display length unit
  double q0 = 1e300, q1 = 0, w0 = 1e300, w1 = 0;
  for (const calibdb::StoredCurve& c : fit.curves) {
    q0 = std::min(q0, c.curve.min_flow_mm3_per_s() * fq);
    q1 = std::max(q1, c.curve.max_flow_mm3_per_s() * fq);
    w0 = std::min(w0, c.curve.min_width().mm() * fw);
    w1 = std::max(w1, c.curve.max_width().mm() * fw);
  }
  for (const calibdb::MeasurementResidual& r : residuals.rows) {
    q0 = std::min(q0, r.flow_mm3_per_s * fq);
    q1 = std::max(q1, r.flow_mm3_per_s * fq);
    w0 = std::min(w0, r.width.mm() * fw);
    w1 = std::max(w1, r.width.mm() * fw);
  }
  if (!(q1 > q0)) q1 = q0 * 1.1 + 1e-12;
  if (!(w1 > w0)) w1 = w0 * 1.1 + 1e-12;
  const double qpad = 0.04 * (q1 - q0), wpad = 0.04 * (w1 - w0);
  q0 = std::max(0.0, q0 - qpad), q1 += qpad, w0 = std::max(0.0, w0 - wpad), w1 += wpad;
  auto x = [&](double q) { return kLeft + (q - q0) / (q1 - q0) * (kW - kLeft - kRight); };
  auto y = [&](double w) { return kH - kBottom - (w - w0) / (w1 - w0) * (kH - kTop - kBottom); };
  const std::string lu(LengthUnitSymbol(unit)), fu = FlowUnit(unit);

  std::string s = fmt::format(
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" "
      "width=\"{}\" height=\"{}\" viewBox=\"0 0 {} {}\" font-family=\"sans-serif\" "
      "font-size=\"12\">\n",
      kW, kH, kW, kH);
  s += fmt::format(
      "<title>fit {} of profile {}: road width against flow</title>\n<rect width=\"100%\" "
      "height=\"100%\" fill=\"white\"/>\n",
      fit.id, Escape(fit.profile));
  s += fmt::format("<text x=\"{}\" y=\"24\" font-size=\"14\">fit {} of {} ({}, {})</text>\n", kLeft,
                   fit.id, Escape(fit.profile), calibdb::FlowModelKindName(fit.model),
                   calibdb::FitOriginName(fit.origin));
  // Axes with ticks.
  s += "<g class=\"axes\" stroke=\"black\" fill=\"none\">\n";
  s += fmt::format("<line x1=\"{0}\" y1=\"{1}\" x2=\"{2}\" y2=\"{1}\"/>\n", kLeft, kH - kBottom,
                   kW - kRight);
  s += fmt::format("<line x1=\"{0}\" y1=\"{1}\" x2=\"{0}\" y2=\"{2}\"/>\n", kLeft, kH - kBottom,
                   kTop);
  s += "</g>\n<g class=\"ticks\" font-size=\"10\">\n";
  const double qs = TickStep(q0, q1), ws = TickStep(w0, w1);
  for (double q = std::ceil(q0 / qs) * qs; q <= q1; q += qs) {
    s += fmt::format(
        "<line x1=\"{0:.2f}\" y1=\"{1}\" x2=\"{0:.2f}\" y2=\"{2}\" stroke=\"black\"/><text "
        "x=\"{0:.2f}\" y=\"{3}\" text-anchor=\"middle\">{4:.3g}</text>\n",
        x(q), kH - kBottom, kH - kBottom + 5, kH - kBottom + 18, q);
  }
  for (double w = std::ceil(w0 / ws) * ws; w <= w1; w += ws) {
    s += fmt::format(
        "<line x1=\"{0}\" y1=\"{1:.2f}\" x2=\"{2}\" y2=\"{1:.2f}\" stroke=\"black\"/><text "
        "x=\"{3}\" y=\"{4:.2f}\" text-anchor=\"end\">{5:.4g}</text>\n",
        kLeft - 5, y(w), kLeft, kLeft - 8, y(w) + 3, w);
  }
  s += "</g>\n";
  s += fmt::format(
      "<text class=\"x-label\" x=\"{}\" y=\"{}\" text-anchor=\"middle\">flow ({})</text>\n",
      (kLeft + kW - kRight) / 2, kH - 25, fu);
  s += fmt::format(
      "<text class=\"y-label\" x=\"20\" y=\"{0}\" text-anchor=\"middle\" transform=\"rotate(-90 "
      "20 {0})\">road width ({1})</text>\n",
      (kTop + kH - kBottom) / 2, lu);
  // Curves over their valid ranges, their points, and a legend.
  for (size_t i = 0; i < fit.curves.size(); ++i) {
    const calibdb::FlowCurve& c = fit.curves[i].curve;
    const char* colour = kColours[i % std::size(kColours)];
    std::string pts;
    const double a = c.min_flow_mm3_per_s(), b = c.max_flow_mm3_per_s();
    for (int k = 0; k < kSamples; ++k) {
      const double q = a * std::pow(b / a, k / (kSamples - 1.0));
      pts += fmt::format("{:.2f},{:.2f} ", x(q * fq), y(c.WidthMm(q) * fw));
    }
    s += fmt::format(
        "<polyline class=\"curve\" data-thickness-mm=\"{:.6g}\" data-min-width=\"{:.6g}\" "
        "data-max-width=\"{:.6g}\" fill=\"none\" stroke=\"{}\" stroke-width=\"2\" "
        "points=\"{}\"/>\n",
        c.thickness().mm(), c.min_width().mm() * fw, c.max_width().mm() * fw, colour, pts);
    s += fmt::format(
        "<text class=\"legend\" x=\"{}\" y=\"{}\" fill=\"{}\">{} layer, {} to {}</text>\n",
        kW - kRight + 10, kTop + 20 + 18 * i, colour, Len(c.thickness(), unit),
        Len(c.min_width(), unit, 1), Len(c.max_width(), unit, 1));
    for (const calibdb::MeasurementResidual& r : residuals.rows) {
      if (std::fabs(r.thickness.mm() - c.thickness().mm()) > calibdb::kSameThicknessMm) continue;
      const double px = x(r.flow_mm3_per_s * fq), py = y(r.width.mm() * fw);
      if (r.flagged) {
        s += fmt::format(
            "<circle class=\"outlier\" data-measurement=\"{}\" cx=\"{:.2f}\" cy=\"{:.2f}\" "
            "r=\"6\" fill=\"none\" stroke=\"red\" stroke-width=\"2\"/>\n",
            r.measurement_id, px, py);
      } else {
        s += fmt::format(
            "<circle class=\"point\" data-measurement=\"{}\" cx=\"{:.2f}\" cy=\"{:.2f}\" r=\"3\" "
            "fill=\"{}\"/>\n",
            r.measurement_id, px, py, colour);
      }
    }
  }
  if (!residuals.flagged_ids.empty()) {
    s += fmt::format(
        "<text class=\"legend\" x=\"{}\" y=\"{}\" fill=\"red\">o flagged outlier</text>\n",
        kW - kRight + 10, kTop + 20 + 18 * fit.curves.size());
  }
  return s + "</svg>\n";
}

}  // namespace fdm::cli
