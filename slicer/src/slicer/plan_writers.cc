#include "fdm/slicer/plan_writers.h"

#include <fmt/chrono.h>
#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <iterator>
#include <map>

#include "fdm/common/atomic_file.h"
#include "fdm/common/units.h"

namespace fdm::slicer {
namespace {

template <typename... T>
void Appendf(std::string& out, fmt::format_string<T...> format, T&&... args) {
  fmt::format_to(std::back_inserter(out), format, std::forward<T>(args)...);
}

double In(double mm) { return mm / kMillimetresPerInch; }

// Layers grouped by (tick, thickness), in order: the SSL records.
std::map<std::pair<int64_t, int64_t>, std::vector<const Layer*>> ByZAndThickness(
    const BuildPlan& plan) {
  std::map<std::pair<int64_t, int64_t>, std::vector<const Layer*>> records;
  for (const Region& r : plan.regions) {
    for (const Layer& l : r.layers) {
      records[{l.tick, std::llround(l.thickness_mm / plan.tick_mm)}].push_back(&l);
    }
  }
  return records;
}

void AppendLe(std::string& out, const void* p, size_t n) {
  out.append(static_cast<const char*>(p), n);  // the host is little-endian (static_assert'ed)
}

static_assert(std::endian::native == std::endian::little, "CLI binary is little-endian");

}  // namespace

std::string ThicknessColour(double thickness_mm, const SlicingParameters& p) {
  static const char* kPalette[] = {"#2f6fd0", "#2ca25f", "#f08c20", "#d7301f", "#7b3294"};
  std::vector<double> sorted;
  for (Length t : p.thicknesses) sorted.push_back(t.mm());
  std::sort(sorted.begin(), sorted.end());
  for (size_t i = 0; i < sorted.size() && i < 5; ++i) {
    if (std::abs(sorted[i] - thickness_mm) < 1e-9) return kPalette[i];
  }
  return "#8c8c8c";
}

std::string SslText(const BuildPlan& plan, const std::string& name) {
  std::string out = "Slice V0\nFILE(" + name + ")\nUNITS(INCH)\nSLICES()\n";
  for (const auto& [key, layers] : ByZAndThickness(plan)) {
    Appendf(out, "Z {:.5f} {:.5f}\n", In(layers[0]->z_top_mm), In(layers[0]->thickness_mm));
    for (const Layer* l : layers) {
      for (const Contour& c : l->contours) {
        for (const Point2& p : c.points) {
          Appendf(out, "{:.5f} {:.5f}\n", In(p.x), In(p.y));
        }
        out += c.closed ? "C\n" : "O\n";
      }
    }
  }
  out += "END\n";
  return out;
}

std::string CliBytes(const BuildPlan& plan, CliEncoding encoding) {
  const bool binary = encoding == CliEncoding::kBinary;
  mesh::Box3 box;
  for (const Region& r : plan.regions) {
    for (const Layer& l : r.layers) {
      for (const Contour& c : l.contours) {
        for (const Point2& p : c.points) box.Add(mesh::Vec3{p.x, p.y, l.z_top_mm});
      }
    }
  }
  std::string out = "$$HEADERSTART\n";
  out += binary ? "$$BINARY\n" : "$$ASCII\n";
  out += "$$UNITS/00000001.000000\n$$VERSION/200\n";
  Appendf(out, "$$DATE/{:%d%m%y}\n", fmt::gmtime(std::time(nullptr)));
  if (!box.empty()) {
    Appendf(out, "$$DIMENSION/{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f}\n", box.min.x, box.min.y,
            plan.z0_mm, box.max.x, box.max.y, box.max.z);
  }
  Appendf(out, "$$LAYERS/{}\n", plan.steps.size());
  // One label per (part, thickness): under a label, a layer's thickness is the difference to
  // that label's previous layer, as CLI readers expect.
  std::map<std::pair<uint32_t, int64_t>, int32_t> labels;
  auto label_key = [&](const Region& r, const Layer& l) {
    return std::make_pair(r.part, std::llround(l.thickness_mm / plan.tick_mm));
  };
  for (const Region& r : plan.regions) {
    for (const Layer& l : r.layers) {
      auto [it, added] = labels.emplace(label_key(r, l), static_cast<int32_t>(labels.size() + 1));
      if (added) {
        Appendf(out, "$$LABEL/{},part {} {:.4f}mm layers\n", it->second, r.part, l.thickness_mm);
      }
    }
  }
  out += "$$HEADEREND";
  if (!binary) out += "\n$$GEOMETRYSTART\n";
  for (const MachineStep& step : plan.steps) {
    if (binary) {
      const uint16_t cmd = 127;
      const float z = static_cast<float>(step.z_mm);
      AppendLe(out, &cmd, 2);
      AppendLe(out, &z, 4);
    } else {
      Appendf(out, "$$LAYER/{:.4f}\n", step.z_mm);
    }
    for (const LayerRef& ref : step.layers) {
      const Region& r = plan.regions[ref.region];
      const Layer& layer = r.layers[ref.layer];
      const int32_t id = labels.at(label_key(r, layer));
      for (const Contour& c : layer.contours) {
        const int32_t dir = !c.closed ? 2 : c.is_outer() ? 1 : 0;
        // CLI closes a polyline by repeating its first point.
        const int32_t n = static_cast<int32_t>(c.points.size() + (c.closed ? 1 : 0));
        if (binary) {
          const uint16_t cmd = 130;
          AppendLe(out, &cmd, 2);
          AppendLe(out, &id, 4);
          AppendLe(out, &dir, 4);
          AppendLe(out, &n, 4);
          for (int32_t i = 0; i < n; ++i) {
            const Point2& p = c.points[static_cast<size_t>(i) % c.points.size()];
            const float xy[2] = {static_cast<float>(p.x), static_cast<float>(p.y)};
            AppendLe(out, xy, 8);
          }
        } else {
          Appendf(out, "$$POLYLINE/{},{},{}", id, dir, n);
          for (int32_t i = 0; i < n; ++i) {
            const Point2& p = c.points[static_cast<size_t>(i) % c.points.size()];
            Appendf(out, ",{:.4f},{:.4f}", p.x, p.y);
          }
          out += '\n';
        }
      }
    }
  }
  if (!binary) out += "$$GEOMETRYEND\n";
  return out;
}

std::string LayerSvg(const BuildPlan& plan, size_t step_index) {
  const MachineStep& step = plan.steps.at(step_index);
  Box2 box;
  for (const Region& r : plan.regions) {
    for (const Layer& l : r.layers) {
      for (const Contour& c : l.contours) box.Add(c.bounds);
    }
  }
  const double margin = 2.0, w = box.max.x - box.min.x + 2 * margin,
               h = box.max.y - box.min.y + 2 * margin;
  std::string out;
  Appendf(out,
          "<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 {:.3f} {:.3f}\" "
          "width=\"{:.0f}mm\" height=\"{:.0f}mm\">\n",
          w, h, w, h);
  Appendf(out, "<title>z {:.4f} mm ({:.5f} in), {} layers</title>\n", step.z_mm, In(step.z_mm),
          step.layers.size());
  for (const LayerRef& ref : step.layers) {
    const Region& r = plan.regions[ref.region];
    const std::string colour = ThicknessColour(r.layers[ref.layer].thickness_mm, plan.params);
    out += "<path fill-rule=\"evenodd\" fill=\"" + colour + "\" fill-opacity=\"0.6\" stroke=\"" +
           colour + "\" stroke-width=\"0.05\" d=\"";
    for (const Contour& c : r.layers[ref.layer].contours) {
      for (size_t i = 0; i < c.points.size(); ++i) {
        Appendf(out, "{}{:.3f} {:.3f} ", i == 0 ? "M" : "L", c.points[i].x - box.min.x + margin,
                box.max.y - c.points[i].y + margin);
      }
      if (c.closed) out += "Z ";
    }
    out += "\"/>\n";
  }
  out += "</svg>\n";
  return out;
}

std::string SideViewSvg(const BuildPlan& plan, double y_mm) {
  double x_lo = INFINITY, x_hi = -INFINITY, z_hi = plan.z0_mm;
  struct Band {
    double x0, x1, z0, z1;
    double thickness;
  };
  std::vector<Band> bands;
  std::vector<double> xs;
  for (const Region& r : plan.regions) {
    for (const Layer& l : r.layers) {
      // Where the line y = y_mm enters and leaves the layer's material (even-odd over contours).
      xs.clear();
      for (const Contour& c : l.contours) {
        if (!c.closed) continue;
        for (size_t i = 0, j = c.points.size() - 1; i < c.points.size(); j = i++) {
          const Point2 a = c.points[i], b = c.points[j];
          if ((a.y > y_mm) != (b.y > y_mm))
            xs.push_back(a.x + (y_mm - a.y) * (b.x - a.x) / (b.y - a.y));
        }
      }
      std::sort(xs.begin(), xs.end());
      for (size_t i = 0; i + 1 < xs.size(); i += 2) {
        bands.push_back(
            {xs[i], xs[i + 1], l.z_top_mm - l.thickness_mm, l.z_top_mm, l.thickness_mm});
        x_lo = std::min(x_lo, xs[i]);
        x_hi = std::max(x_hi, xs[i + 1]);
        z_hi = std::max(z_hi, l.z_top_mm);
      }
    }
  }
  if (bands.empty()) {
    x_lo = 0;
    x_hi = 1;
  }
  const double margin = 2.0, legend = 10.0;
  const double w = x_hi - x_lo + 2 * margin, h = z_hi - plan.z0_mm + 2 * margin + legend;
  std::string out;
  Appendf(out,
          "<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 {:.3f} {:.3f}\" "
          "width=\"{:.0f}mm\" height=\"{:.0f}mm\">\n<rect width=\"100%\" height=\"100%\" "
          "fill=\"white\"/>\n",
          w, h, w * 4, h * 4);
  Appendf(out, "<title>side view at y = {:.3f} mm, {} slicing</title>\n", y_mm,
          SlicingMethodName(plan.method));
  for (const Band& b : bands) {
    const double x = b.x0 - x_lo + margin, y = z_hi - b.z1 + margin;
    Appendf(out,
            "<rect x=\"{:.4f}\" y=\"{:.4f}\" width=\"{:.4f}\" height=\"{:.4f}\" fill=\"{}\"/>"
            "<line x1=\"{:.4f}\" y1=\"{:.4f}\" x2=\"{:.4f}\" y2=\"{:.4f}\" stroke=\"black\" "
            "stroke-width=\"0.02\"/>\n",
            x, y, b.x1 - b.x0, b.z1 - b.z0, ThicknessColour(b.thickness, plan.params), x, y,
            x + b.x1 - b.x0, y);
  }
  // Legend: one swatch per calibrated thickness.
  double lx = margin;
  const double ly = z_hi - plan.z0_mm + 2 * margin + 2;
  for (Length t : plan.params.thicknesses) {
    Appendf(out,
            "<rect x=\"{:.3f}\" y=\"{:.3f}\" width=\"2.5\" height=\"2.5\" fill=\"{}\"/>"
            "<text x=\"{:.3f}\" y=\"{:.3f}\" font-size=\"2.2\" font-family=\"sans-serif\">"
            "{:.4f} in</text>\n",
            lx, ly, ThicknessColour(t.mm(), plan.params), lx + 3.2, ly + 2.2, t.in());
    lx += 15;
  }
  out += "</svg>\n";
  return out;
}

Status WritePlanFiles(const BuildPlan& plan, const std::string& dir, const std::string& stem,
                      double side_view_y_mm, bool layer_svgs) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return Status::IoError(dir + ": cannot create the directory: " + ec.message());
  const std::string base = dir + "/" + stem;
  FDM_RETURN_IF_ERROR(WriteFileAtomically(base + ".ssl", SslText(plan, stem)));
  FDM_RETURN_IF_ERROR(WriteFileAtomically(base + ".cli", CliBytes(plan, CliEncoding::kAscii)));
  FDM_RETURN_IF_ERROR(WriteFileAtomically(base + ".bin.cli", CliBytes(plan, CliEncoding::kBinary)));
  FDM_RETURN_IF_ERROR(WriteFileAtomically(base + ".side.svg", SideViewSvg(plan, side_view_y_mm)));
  if (!layer_svgs) return Status::Ok();
  const std::string layers_dir = base + ".layers";
  std::filesystem::create_directories(layers_dir, ec);
  if (ec) return Status::IoError(layers_dir + ": cannot create the directory: " + ec.message());
  for (size_t i = 0; i < plan.steps.size(); ++i) {
    FDM_RETURN_IF_ERROR(
        WriteFileAtomically(fmt::format("{}/{:05}.svg", layers_dir, i + 1), LayerSvg(plan, i)));
  }
  return Status::Ok();
}

}  // namespace fdm::slicer
