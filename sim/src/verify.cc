#include "fdm/sim/verify.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>

#include <fmt/format.h>

namespace fdm::sim {
namespace {

struct Tri {
  double x[3], y[3], z[3];
  double nz;  // of the unit normal
};

struct Crossing {
  double z;
  double nz;  // signed: > 0 the surface faces up (the ray leaves the solid)
};

struct Span {
  double lo, hi;
  double nz_lo, nz_hi;  // |n_z| of the facets at each end
};

// Where the vertical line through (px, py) meets the triangle, if it does (edges included).
bool Hit(const Tri& t, double px, double py, double& z) {
  const double d = (t.y[1] - t.y[2]) * (t.x[0] - t.x[2]) + (t.x[2] - t.x[1]) * (t.y[0] - t.y[2]);
  if (std::abs(d) < 1e-18) return false;
  const double a = ((t.y[1] - t.y[2]) * (px - t.x[2]) + (t.x[2] - t.x[1]) * (py - t.y[2])) / d;
  const double b = ((t.y[2] - t.y[0]) * (px - t.x[2]) + (t.x[0] - t.x[2]) * (py - t.y[2])) / d;
  const double c = 1.0 - a - b;
  constexpr double kEps = -1e-12;
  if (a < kEps || b < kEps || c < kEps) return false;
  z = a * t.z[0] + b * t.z[1] + c * t.z[2];
  return true;
}

// The length of `a` not covered by `b` (both sorted, disjoint).
template <typename A, typename B>
double Uncovered(const A& a, const B& b) {
  double total = 0.0;
  for (const auto& s : a) {
    double lo = s.lo, covered = 0.0;
    for (const auto& t : b) {
      const double l = std::max<double>(lo, t.lo), h = std::min<double>(s.hi, t.hi);
      if (h > l) covered += h - l;
    }
    total += std::max(0.0, (s.hi - s.lo) - covered);
  }
  return total;
}

struct Stair {
  double min_d = 1e300, max_d = -1e300;
  double max_nz = 0.0, sum_nz = 0.0;
  uint64_t points = 0;
};

}  // namespace

Result<VerifyResult> Verify(const Deposit& deposit, const mesh::Mesh& mesh,
                            const VerifyOptions& o) {
  VerifyResult r;
  r.c_max_mm = o.c_max_mm;
  r.reachable_nz = o.c_max_mm / o.l_min_mm;
  // The mesh in the build's frame; its volume; its facets binned in xy.
  std::vector<Tri> tris;
  tris.reserve(mesh.facets.size());
  double volume6 = 0.0;
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  for (uint32_t f = 0; f < mesh.facets.size(); ++f) {
    const mesh::Vec3 a = mesh.corner(f, 0) + o.offset_mm, b = mesh.corner(f, 1) + o.offset_mm,
                     c = mesh.corner(f, 2) + o.offset_mm;
    const mesh::Vec3 n = mesh::Cross(b - a, c - a);
    volume6 += mesh::Dot(a, mesh::Cross(b, c));
    const double len = std::sqrt(mesh::Dot(n, n));
    if (!(len > 0.0) || std::abs(n.z / len) < 1e-9) continue;  // vertical: no crossing
    tris.push_back({{a.x, b.x, c.x}, {a.y, b.y, c.y}, {a.z, b.z, c.z}, n.z / len});
    for (const mesh::Vec3& v : {a, b, c}) {
      x0 = std::min(x0, v.x);
      y0 = std::min(y0, v.y);
      x1 = std::max(x1, v.x);
      y1 = std::max(y1, v.y);
    }
  }
  r.mesh_volume_mm3 = volume6 / 6.0;
  if (!(r.mesh_volume_mm3 > 0.0) || tris.empty()) {
    return Status::DataError("the mesh encloses no volume: there is nothing to verify against");
  }
  const double cell = deposit.cell_mm();
  const double bin = std::max(0.5, 4.0 * cell);
  const int64_t nbx = static_cast<int64_t>(std::ceil((x1 - x0) / bin)) + 1;
  const int64_t nby = static_cast<int64_t>(std::ceil((y1 - y0) / bin)) + 1;
  if (nbx * nby > 4'000'000) {
    return Status::DataError(
        fmt::format("the mesh spans {:.0f} x {:.0f} mm, too large to verify", x1 - x0, y1 - y0));
  }
  std::vector<std::vector<uint32_t>> bins(static_cast<size_t>(nbx * nby));
  for (uint32_t k = 0; k < tris.size(); ++k) {
    const Tri& t = tris[k];
    const auto [xa, xb] = std::minmax({t.x[0], t.x[1], t.x[2]});
    const auto [ya, yb] = std::minmax({t.y[0], t.y[1], t.y[2]});
    for (int64_t bj = static_cast<int64_t>((ya - y0) / bin); bj <= (yb - y0) / bin; ++bj) {
      for (int64_t bi = static_cast<int64_t>((xa - x0) / bin); bi <= (xb - x0) / bin; ++bi) {
        bins[bj * nbx + bi].push_back(k);
      }
    }
  }
  // Every cell over both extents.
  CellBounds cb = deposit.Bounds();
  const int64_t mi0 = static_cast<int64_t>(std::floor(x0 / cell)),
                mi1 = static_cast<int64_t>(std::floor(x1 / cell)),
                mj0 = static_cast<int64_t>(std::floor(y0 / cell)),
                mj1 = static_cast<int64_t>(std::floor(y1 / cell));
  if (cb.empty()) cb = {mi0, mj0, mi1, mj1};
  const int64_t i0 = std::min(cb.x0, mi0), i1 = std::max(cb.x1, mi1);
  const int64_t j0 = std::min(cb.y0, mj0), j1 = std::max(cb.y1, mj1);
  constexpr int64_t kMaxColumns = 400'000'000;
  if ((i1 - i0 + 1) * (j1 - j0 + 1) > kMaxColumns) {
    return Status::DataError(fmt::format(
        "the part and the deposit span {:.0f} x {:.0f} mm, more than {} columns of {} mm",
        (i1 - i0 + 1) * cell, (j1 - j0 + 1) * cell, kMaxColumns, cell));
  }
  std::map<std::pair<int64_t, int>, Stair> stairs;  // (z in um, facing) -> stair
  std::vector<Crossing> crossings;
  std::vector<Span> solid;
  double excess = 0.0, missing = 0.0;
  auto note = [&](double d, double nz, double px, double py, double pz, int facing) {
    ++r.surface_points;
    if (std::abs(d) > std::abs(r.max_deviation_mm)) {
      r.max_deviation_mm = d;
      r.max_deviation_at_mm = {px, py, pz};
      r.max_deviation_nz = nz;
    }
    if (nz < 0.02 || nz > 0.999) return;
    Stair& s = stairs[{std::lround(pz * 1000.0), facing}];
    s.min_d = std::min(s.min_d, d);
    s.max_d = std::max(s.max_d, d);
    s.max_nz = std::max(s.max_nz, nz);
    s.sum_nz += nz;
    ++s.points;
  };
  for (int64_t j = j0; j <= j1; ++j) {
    const double py = (static_cast<double>(j) + 0.5) * cell;
    for (int64_t i = i0; i <= i1; ++i) {
      const double px = (static_cast<double>(i) + 0.5) * cell;
      crossings.clear();
      solid.clear();
      if (px >= x0 && px <= x1 && py >= y0 && py <= y1) {
        const int64_t bi = static_cast<int64_t>((px - x0) / bin),
                      bj = static_cast<int64_t>((py - y0) / bin);
        for (uint32_t k : bins[bj * nbx + bi]) {
          double z;
          if (Hit(tris[k], px, py, z)) crossings.push_back({z, tris[k].nz});
        }
      }
      std::sort(crossings.begin(), crossings.end(),
                [](const Crossing& a, const Crossing& b) { return a.z < b.z; });
      // The solid's spans by winding; a ray through an edge meets both facets: count it once.
      int winding = 0;
      double start = 0.0, start_nz = 0.0;
      for (size_t k = 0; k < crossings.size(); ++k) {
        const Crossing& c = crossings[k];
        if (k > 0 && std::abs(c.z - crossings[k - 1].z) < 1e-7 &&
            (c.nz > 0) == (crossings[k - 1].nz > 0)) {
          continue;
        }
        if (c.nz < 0) {
          if (winding++ == 0) {
            start = c.z;
            start_nz = -c.nz;
          }
        } else if (winding > 0 && --winding == 0) {
          solid.push_back({start, c.z, start_nz, c.nz});
        }
      }
      const std::span<const ZInterval> laid = deposit.Column(i, j);
      if (laid.empty() && solid.empty()) continue;
      ++r.columns;
      excess += Uncovered(laid, solid);
      missing += Uncovered(solid, laid);
      if (solid.empty()) continue;
      // Each span of the solid against the deposit's outermost boundaries near it: the lowest
      // bottom and the highest top of the intervals that reach within the window of it.
      for (const Span& sp : solid) {
        double lo = 1e300, hi = -1e300;
        uint64_t n = 0;
        for (const ZInterval& z : laid) {
          if (z.hi < sp.lo - o.surface_window_mm || z.lo > sp.hi + o.surface_window_mm) continue;
          lo = std::min(lo, static_cast<double>(z.lo));
          hi = std::max(hi, static_cast<double>(z.hi));
          ++n;
        }
        if (n == 0) continue;
        r.inner_boundaries += 2 * (n - 1);
        if (std::abs(hi - sp.hi) <= o.surface_window_mm) {
          note((hi - sp.hi) * sp.nz_hi, sp.nz_hi, px, py, hi, +1);
        }
        if (std::abs(lo - sp.lo) <= o.surface_window_mm) {
          note((sp.lo - lo) * sp.nz_lo, sp.nz_lo, px, py, lo, -1);
        }
      }
    }
  }
  const double area = cell * cell;
  r.deposited_volume_mm3 = deposit.VolumeMm3();
  r.volume_error_percent = 100.0 * (r.deposited_volume_mm3 - r.mesh_volume_mm3) / r.mesh_volume_mm3;
  r.excess_mm3 = excess * area;
  r.missing_mm3 = missing * area;
  // Stairs into |n_z| bins of 0.05 by their mean slope.
  std::map<int, CuspBin> by_bin;
  for (const auto& [key, s] : stairs) {
    const double cusp = s.max_d - s.min_d;
    const int b = std::min(19, static_cast<int>(s.sum_nz / s.points / 0.05));
    CuspBin& cbin = by_bin[b];
    cbin.nz_lo = b * 0.05;
    cbin.nz_hi = (b + 1) * 0.05;
    cbin.points += s.points;
    ++cbin.stairs;
    cbin.max_cusp_mm = std::max(cbin.max_cusp_mm, cusp);
    cbin.mean_cusp_mm += cusp;
    cbin.max_deviation_mm = std::max({cbin.max_deviation_mm, std::abs(s.min_d), std::abs(s.max_d)});
    if (s.max_nz <= r.reachable_nz)
      r.max_reachable_cusp_mm = std::max(r.max_reachable_cusp_mm, cusp);
  }
  for (auto& [b, cbin] : by_bin) {
    cbin.mean_cusp_mm /= static_cast<double>(cbin.stairs);
    r.cusp_bins.push_back(cbin);
  }
  return r;
}

}  // namespace fdm::sim

#include <iterator>

#include <nlohmann/json.hpp>

namespace fdm::sim {

mesh::Vec3 CentroidOffset(const Deposit& deposit, const mesh::Mesh& mesh) {
  // The mesh's centroid by signed tetrahedra from the origin; its lowest z.
  double v6 = 0.0, z_min = 1e300;
  mesh::Vec3 m{};
  for (uint32_t f = 0; f < mesh.facets.size(); ++f) {
    const mesh::Vec3 a = mesh.corner(f, 0), b = mesh.corner(f, 1), c = mesh.corner(f, 2);
    const double v = mesh::Dot(a, mesh::Cross(b, c));
    v6 += v;
    m = m + (a + b + c) * (v / 4.0);
    z_min = std::min({z_min, a.z, b.z, c.z});
  }
  double dv = 0.0, dx = 0.0, dy = 0.0;
  const double cell = deposit.cell_mm();
  deposit.ForEachColumn([&](int64_t i, int64_t j, std::span<const ZInterval> col) {
    double h = 0.0;
    for (const ZInterval& z : col) h += static_cast<double>(z.hi) - z.lo;
    dv += h;
    dx += h * (static_cast<double>(i) + 0.5) * cell;
    dy += h * (static_cast<double>(j) + 0.5) * cell;
  });
  if (!(v6 > 0.0) || !(dv > 0.0)) return {0.0, 0.0, mesh.facets.empty() ? 0.0 : -z_min};
  return {dx / dv - m.x / v6, dy / dv - m.y / v6, -z_min};
}

std::string VerifyResultJson(const VerifyResult& r) {
  using nlohmann::json;
  json j;
  j["mesh_volume_mm3"] = r.mesh_volume_mm3;
  j["deposited_volume_mm3"] = r.deposited_volume_mm3;
  j["volume_error_percent"] = r.volume_error_percent;
  j["excess_mm3"] = r.excess_mm3;
  j["missing_mm3"] = r.missing_mm3;
  j["max_deviation_mm"] = r.max_deviation_mm;
  j["max_deviation_at_mm"] = {r.max_deviation_at_mm.x, r.max_deviation_at_mm.y,
                              r.max_deviation_at_mm.z};
  j["max_deviation_abs_nz"] = r.max_deviation_nz;
  j["surface_points"] = r.surface_points;
  j["inner_boundaries"] = r.inner_boundaries;
  j["columns"] = r.columns;
  j["c_max_mm"] = r.c_max_mm;
  j["reachable_abs_nz"] = r.reachable_nz;
  j["max_reachable_cusp_mm"] = r.max_reachable_cusp_mm;
  json bins = json::array();
  for (const CuspBin& b : r.cusp_bins) {
    bins.push_back({{"abs_nz_from", b.nz_lo},
                    {"abs_nz_to", b.nz_hi},
                    {"points", b.points},
                    {"stairs", b.stairs},
                    {"max_cusp_mm", b.max_cusp_mm},
                    {"mean_cusp_mm", b.mean_cusp_mm},
                    {"max_deviation_mm", b.max_deviation_mm}});
  }
  j["cusp_by_abs_nz"] = bins;
  return j.dump(2);
}

std::string VerifyResultText(const VerifyResult& r) {
  std::string s;
  auto out = std::back_inserter(s);
  fmt::format_to(out, "mesh volume        {:12.3f} mm3\n", r.mesh_volume_mm3);
  fmt::format_to(out, "deposited volume   {:12.3f} mm3  ({:+.2f} %)\n", r.deposited_volume_mm3,
                 r.volume_error_percent);
  fmt::format_to(out, "outside the part   {:12.3f} mm3, inside left empty {:.3f} mm3\n",
                 r.excess_mm3, r.missing_mm3);
  fmt::format_to(out,
                 "largest deviation  {:12.4f} mm along the normal, at ({:.3f}, {:.3f}, {:.3f}) "
                 "mm, |n_z| {:.3f}\n",
                 r.max_deviation_mm, r.max_deviation_at_mm.x, r.max_deviation_at_mm.y,
                 r.max_deviation_at_mm.z, r.max_deviation_nz);
  fmt::format_to(out,
                 "cusp (C_max {:.4f} mm, reachable where |n_z| <= {:.3f}): worst {:.4f} mm\n\n",
                 r.c_max_mm, r.reachable_nz, r.max_reachable_cusp_mm);
  fmt::format_to(out, "{:>12} {:>9} {:>7} {:>14} {:>14} {:>14}\n", "|n_z|", "points", "stairs",
                 "max cusp mm", "mean cusp mm", "max dev mm");
  for (const CuspBin& b : r.cusp_bins) {
    fmt::format_to(out, "{:5.2f}-{:5.2f} {:9} {:7} {:14.4f} {:14.4f} {:14.4f}\n", b.nz_lo, b.nz_hi,
                   b.points, b.stairs, b.max_cusp_mm, b.mean_cusp_mm, b.max_deviation_mm);
  }
  return s;
}

}  // namespace fdm::sim
