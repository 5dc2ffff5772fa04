#include "fdm/slicer/split_layers.h"

#include <clipper.hpp>

#include <algorithm>
#include <cmath>

#include "clipper_contour.h"

namespace fdm::slicer {
namespace {

constexpr double kScale = 1e6;           // nanometres, as contour_union.h
constexpr double kArcTolerance = 500.0;  // 0.5 um, in Clipper units

using ClipperLib::Paths;

double AreaMm2(const Paths& paths) {
  double a = 0.0;
  for (const ClipperLib::Path& p : paths) a += ClipperLib::Area(p);
  return a / (kScale * kScale);
}

// The set operation `op` of two areas, each by the positive winding rule.
Paths Combine(const Paths& a, const Paths& b, ClipperLib::ClipType op) {
  ClipperLib::Clipper c;
  c.AddPaths(a, ClipperLib::ptSubject, true);
  c.AddPaths(b, ClipperLib::ptClip, true);
  Paths out;
  c.Execute(op, out, ClipperLib::pftPositive, ClipperLib::pftPositive);
  return out;
}

// The area the paths enclose (outers counter-clockwise, holes clockwise) as non-overlapping paths.
Paths Normalize(const Paths& a) { return Combine(a, {}, ClipperLib::ctUnion); }

Paths Offset(const Paths& a, double delta) {
  ClipperLib::ClipperOffset o(2.0, kArcTolerance);
  o.AddPaths(a, ClipperLib::jtRound, ClipperLib::etClosedPolygon);
  Paths out;
  o.Execute(out, delta);
  return out;
}

Paths PathsOf(std::span<const Contour> contours) {
  return Normalize(internal::ToClipperPaths(contours, kScale));
}

bool AllClosed(const Layer& l) {
  return std::all_of(l.contours.begin(), l.contours.end(),
                     [](const Contour& c) { return c.closed; });
}

void Measure(Layer& layer) {
  layer.area_mm2 = 0.0;
  layer.perimeter_mm = 0.0;
  for (const Contour& c : layer.contours) {
    layer.area_mm2 += c.area_mm2;
    layer.perimeter_mm += Perimeter(c.points, c.closed);
  }
}

uint32_t ShellOf(const Layer& l) {
  return l.contours.empty() ? mesh::kNoShell : l.contours[0].shell;
}

double MaxNz(const Layer& l) {
  double nz = 0.0;
  for (const Contour& c : l.contours) nz = std::max(nz, c.max_abs_nz);
  return nz;
}

}  // namespace

std::vector<Contour> InsetContours(std::span<const Contour> contours, Length band) {
  const Paths inset = Normalize(Offset(PathsOf(contours), -band.mm() * kScale));
  double nz = 0.0;
  for (const Contour& c : contours) nz = std::max(nz, c.max_abs_nz);
  return internal::FromClipperPaths(inset, kScale,
                                    contours.empty() ? mesh::kNoShell : contours[0].shell, nz);
}

void SplitRegionInterior(Region& region, int64_t tick_lo, const SlicingParameters& params,
                         double z0_mm, double tick_mm) {
  std::vector<int64_t> calibrated;
  for (Length t : params.thicknesses) calibrated.push_back(std::llround(t.mm() / tick_mm));
  std::sort(calibrated.rbegin(), calibrated.rend());  // thickest first
  const double band = params.split_band.mm() * kScale;
  auto ticks_of = [&](const Layer& l) { return std::llround(l.thickness_mm / tick_mm); };

  std::vector<Layer> out;
  std::vector<Layer>& in = region.layers;
  size_t i = 0;
  while (i < in.size()) {
    const int64_t t = ticks_of(in[i]);
    const int64_t bottom = in[i].tick - t;
    // The thickest calibrated T = k t that starts here on its own grid from the slab's plane and
    // whose k thin layers all hold material.
    size_t k = 0;
    int64_t thick = 0;
    for (int64_t c : calibrated) {
      if (c <= t || c % t != 0 || (bottom - tick_lo) % c != 0) continue;
      const size_t n = static_cast<size_t>(c / t);
      if (i + n > in.size()) continue;
      bool run = true;
      for (size_t j = 0; j < n && run; ++j) {
        const Layer& l = in[i + j];
        run = ticks_of(l) == t && l.tick == bottom + static_cast<int64_t>(j + 1) * t &&
              AllClosed(l) && l.role == LayerRole::kWhole;
      }
      if (run) {
        k = n;
        thick = c;
        break;
      }
    }
    if (k == 0) {
      out.push_back(std::move(in[i++]));
      continue;
    }
    // The interior every thin layer of the run holds, opened so that no sliver is laid thick.
    std::vector<Paths> whole(k);
    Paths interior;
    for (size_t j = 0; j < k; ++j) {
      whole[j] = PathsOf(in[i + j].contours);
      const Paths inset = Normalize(Offset(whole[j], -band));
      interior = j == 0 ? inset : Combine(interior, inset, ClipperLib::ctIntersection);
    }
    interior = Normalize(Offset(Normalize(Offset(interior, -band / 4)), band / 4));
    // The opening may round a corner out by Clipper's arc tolerance: keep it inside the inset.
    for (size_t j = 0; j < k; ++j) {
      interior = Combine(interior, Offset(whole[j], -band), ClipperLib::ctIntersection);
    }
    if (AreaMm2(interior) <= 0.0) {
      for (size_t j = 0; j < k; ++j) out.push_back(std::move(in[i + j]));
      i += k;
      continue;
    }
    const Layer& last = in[i + k - 1];
    Layer core;
    core.index = last.index;
    core.tick = last.tick;
    core.z_top_mm = z0_mm + static_cast<double>(core.tick) * tick_mm;
    core.thickness_mm = static_cast<double>(thick) * tick_mm;
    core.role = LayerRole::kInterior;
    core.contours = internal::FromClipperPaths(interior, kScale, ShellOf(last), MaxNz(last));
    Measure(core);
    for (size_t j = 0; j < k; ++j) {
      Layer& l = in[i + j];
      l.contours = internal::FromClipperPaths(Combine(whole[j], interior, ClipperLib::ctDifference),
                                              kScale, ShellOf(l), MaxNz(l));
      l.role = LayerRole::kBand;
      Measure(l);
      out.push_back(std::move(l));
    }
    out.push_back(std::move(core));
    i += k;
  }
  region.layers = std::move(out);
}

const Layer* InteriorOver(const Region& region, const Layer& layer) {
  for (const Layer& l : region.layers) {
    if (l.role != LayerRole::kInterior) continue;
    if (l.z_top_mm - l.thickness_mm < layer.z_top_mm - 1e-9 && layer.z_top_mm <= l.z_top_mm + 1e-9)
      return &l;
  }
  return nullptr;
}

SplitCheck CheckRegionSplit(const Region& split, const Region& whole) {
  SplitCheck c;
  for (const Layer& l : split.layers) {
    if (l.role == LayerRole::kInterior) {
      ++c.interior_layers;
      continue;
    }
    ++c.thin_layers;
    const Paths band = PathsOf(l.contours);
    const Layer* core_layer = InteriorOver(split, l);
    const Paths core = core_layer ? PathsOf(core_layer->contours) : Paths{};
    const auto same = std::find_if(whole.layers.begin(), whole.layers.end(),
                                   [&](const Layer& w) { return w.tick == l.tick; });
    const Paths section = same == whole.layers.end() ? Paths{} : PathsOf(same->contours);
    c.whole_mm2 += AreaMm2(section);
    c.overlap_mm2 += AreaMm2(Combine(band, core, ClipperLib::ctIntersection));
    c.uncovered_mm2 += AreaMm2(
        Combine(section, Combine(band, core, ClipperLib::ctUnion), ClipperLib::ctDifference));
    c.interior_over_air_mm2 += AreaMm2(Combine(core, section, ClipperLib::ctDifference));
    c.band_outside_mm2 += AreaMm2(Combine(band, section, ClipperLib::ctDifference));
  }
  return c;
}

}  // namespace fdm::slicer
