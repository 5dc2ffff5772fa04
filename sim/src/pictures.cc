#include "fdm/sim/pictures.h"

#include <algorithm>
#include <cmath>
#include <iterator>

#include <fmt/format.h>

namespace fdm::sim {
namespace {

constexpr double kPxPerMm = 10.0;

void Header(std::string& s, double w_mm, double h_mm, std::string_view title) {
  fmt::format_to(std::back_inserter(s),
                 "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{:.0f}\" height=\"{:.0f}\" "
                 "viewBox=\"0 0 {:.3f} {:.3f}\">\n<title>{}</title>\n"
                 "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n",
                 w_mm * kPxPerMm, h_mm * kPxPerMm, w_mm, h_mm, title);
}

}  // namespace

std::string SideSectionSvg(const Deposit& d, double y_mm, const mesh::Mesh* mesh,
                           mesh::Vec3 offset) {
  const CellBounds b = d.Bounds();
  const double c = d.cell_mm();
  const int64_t j = static_cast<int64_t>(std::floor(y_mm / c));
  double z_top = 1.0;
  for (int64_t i = b.x0; i <= b.x1; ++i) {
    for (const ZInterval& z : d.Column(i, j)) z_top = std::max(z_top, static_cast<double>(z.hi));
  }
  const double margin = 1.0;
  const double left = (b.empty() ? 0.0 : b.x0 * c) - margin;
  const double width = (b.empty() ? 1.0 : (b.x1 - b.x0 + 1) * c) + 2 * margin;
  const double height = z_top + 2 * margin;
  std::string s;
  Header(s, width, height, fmt::format("deposit cut at y = {:.3f} mm", y_mm));
  // z up: flip the y axis about the platform.
  fmt::format_to(std::back_inserter(s), "<g transform=\"translate({:.3f} {:.3f}) scale(1 -1)\">\n",
                 -left, height - margin);
  // Runs of columns with the same intervals are one rectangle per interval.
  for (int64_t i = b.x0; i <= b.x1;) {
    const std::span<const ZInterval> col = d.Column(i, j);
    int64_t k = i + 1;
    while (k <= b.x1) {
      const std::span<const ZInterval> next = d.Column(k, j);
      if (!std::equal(col.begin(), col.end(), next.begin(), next.end(),
                      [](const ZInterval& a, const ZInterval& z) {
                        return a.lo == z.lo && a.hi == z.hi;
                      })) {
        break;
      }
      ++k;
    }
    for (const ZInterval& z : col) {
      fmt::format_to(std::back_inserter(s),
                     "<rect x=\"{:.3f}\" y=\"{:.4f}\" width=\"{:.3f}\" height=\"{:.4f}\" "
                     "fill=\"#4a78b5\"/>\n",
                     i * c, z.lo, (k - i) * c, z.hi - z.lo);
    }
    i = k;
  }
  if (mesh != nullptr) {
    // The mesh's section: each facet crossing the plane y = y_mm gives a segment.
    for (uint32_t f = 0; f < mesh->facets.size(); ++f) {
      mesh::Vec3 p[3];
      for (int k = 0; k < 3; ++k) p[k] = mesh->corner(f, k) + offset;
      double xs[2], zs[2];
      int n = 0;
      for (int k = 0; k < 3 && n < 2; ++k) {
        const mesh::Vec3 a = p[k], e = p[(k + 1) % 3];
        if ((a.y - y_mm) * (e.y - y_mm) >= 0.0 || a.y == e.y) continue;
        const double t = (y_mm - a.y) / (e.y - a.y);
        xs[n] = a.x + t * (e.x - a.x);
        zs[n] = a.z + t * (e.z - a.z);
        ++n;
      }
      if (n == 2) {
        fmt::format_to(std::back_inserter(s),
                       "<line x1=\"{:.4f}\" y1=\"{:.4f}\" x2=\"{:.4f}\" y2=\"{:.4f}\" "
                       "stroke=\"#d62728\" stroke-width=\"0.02\"/>\n",
                       xs[0], zs[0], xs[1], zs[1]);
      }
    }
  }
  s += "</g>\n</svg>\n";
  return s;
}

std::string TopViewSvg(const Deposit& d) {
  const CellBounds b = d.Bounds();
  const double c = d.cell_mm();
  std::string s;
  if (b.empty()) {
    Header(s, 10, 10, "nothing was deposited");
    s += "</svg>\n";
    return s;
  }
  const int64_t nx = b.x1 - b.x0 + 1, ny = b.y1 - b.y0 + 1;
  const int64_t step = std::max<int64_t>(1, (std::max(nx, ny) + 511) / 512);
  double z_max = 0.0;
  d.ForEachColumn([&](int64_t, int64_t, std::span<const ZInterval> col) {
    z_max = std::max(z_max, static_cast<double>(col.back().hi));
  });
  Header(s, nx * c, ny * c, fmt::format("deposit from above: column tops, 0 to {:.3f} mm", z_max));
  const double px = step * c;
  for (int64_t j = b.y0; j <= b.y1; j += step) {
    // y up: row j is drawn from the top of the picture down.
    const double y = (b.y1 - j - step + 1) * c;
    for (int64_t i = b.x0; i <= b.x1;) {
      const std::span<const ZInterval> col = d.Column(i, j);
      const int shade = col.empty() ? -1 : static_cast<int>(40 + 200 * col.back().hi / z_max);
      int64_t k = i + step;
      while (k <= b.x1) {
        const std::span<const ZInterval> next = d.Column(k, j);
        const int ns = next.empty() ? -1 : static_cast<int>(40 + 200 * next.back().hi / z_max);
        if (ns != shade) break;
        k += step;
      }
      if (shade >= 0) {
        fmt::format_to(std::back_inserter(s),
                       "<rect x=\"{:.3f}\" y=\"{:.3f}\" width=\"{:.3f}\" height=\"{:.3f}\" "
                       "fill=\"rgb({},{},{})\"/>\n",
                       (i - b.x0) * c, y, (k - i) * c, px, shade, shade, shade);
      }
      i = k;
    }
  }
  s += "</svg>\n";
  return s;
}

}  // namespace fdm::sim
