#include "fdm/slicer/slicing_parameters.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace fdm::slicer {
namespace {

std::string In(Length l) { return FormatLength(l, LengthUnit::kInch, 5); }
// For values that may be far below 0.00001 in: the significant digits, "1e-07in".
std::string InPrecise(Length l) { return fmt::format("{:g}in", l.in()); }

constexpr int kMaxLayersPerSlab = 64;
constexpr size_t kMaxThicknesses = 8;

// How many layers of `thickness` fit in L_max, in floating point (so a tiny thickness cannot
// overflow an integer before it is refused).
double LayersIn(Length l_max, Length thickness) { return l_max.mm() / thickness.mm(); }

bool Divides(Length thickness, Length l_max) {
  double n = l_max.mm() / thickness.mm();
  return std::abs(n - std::round(n)) < 1e-6 && std::round(n) >= 1;
}

}  // namespace

std::string_view SlicingMethodName(SlicingMethod method) {
  switch (method) {
    case SlicingMethod::kUniform:
      return "uniform";
    case SlicingMethod::kConventional:
      return "conventional";
    case SlicingMethod::kLocal:
      return "local";
    case SlicingMethod::kLocalSplit:
      return "local-split";
  }
  return "unknown";
}

Result<SlicingMethod> ParseSlicingMethod(std::string_view text) {
  if (text == "uniform") return SlicingMethod::kUniform;
  if (text == "conventional") return SlicingMethod::kConventional;
  if (text == "local") return SlicingMethod::kLocal;
  if (text == "local-split") return SlicingMethod::kLocalSplit;
  return Status::InvalidArgument("unknown slicing method '" + std::string(text) +
                                 "' (uniform, conventional, local or local-split)");
}

int LayersPerSlab(const SlicingParameters& params, Length thickness) {
  return static_cast<int>(std::lround(params.l_max.mm() / thickness.mm()));
}

Status Validate(const SlicingParameters& p) {
  auto positive = [](Length l, const char* name) {
    if (std::isfinite(l.mm()) && l.mm() > 0) return Status::Ok();
    return Status::InvalidArgument(std::string(name) + " must be a positive length, not " + In(l));
  };
  FDM_RETURN_IF_ERROR(positive(p.l_max, "L_max"));
  FDM_RETURN_IF_ERROR(positive(p.l_min, "L_min"));
  FDM_RETURN_IF_ERROR(positive(p.c_max, "C_max"));
  FDM_RETURN_IF_ERROR(positive(p.uniform_thickness, "the uniform thickness"));
  FDM_RETURN_IF_ERROR(positive(p.split_band, "the split band"));
  if (p.l_min > p.l_max) {
    return Status::InvalidArgument("L_min " + In(p.l_min) + " is more than L_max " + In(p.l_max));
  }
  if (!Divides(p.l_min, p.l_max)) {
    return Status::InvalidArgument("L_min " + In(p.l_min) + " does not divide L_max " +
                                   In(p.l_max) + " into a whole number of layers");
  }
  if (!(p.proximity.mm() >= 0) || !(p.virtual_tolerance.mm() >= 0)) {
    return Status::InvalidArgument("the matching tolerances must be lengths >= 0");
  }
  if (p.thicknesses.empty()) {
    return Status::InvalidArgument("no calibrated thin-layer thickness given");
  }
  for (Length t : p.thicknesses) {
    FDM_RETURN_IF_ERROR(positive(t, "a calibrated thickness"));
    if (t < p.l_min - Length::Mm(1e-9) || t > p.l_max + Length::Mm(1e-9)) {
      return Status::InvalidArgument("calibrated thickness " + In(t) + " lies outside [L_min " +
                                     In(p.l_min) + ", L_max " + In(p.l_max) + "]");
    }
    if (!Divides(t, p.l_max)) {
      return Status::InvalidArgument("calibrated thickness " + In(t) + " does not divide L_max " +
                                     In(p.l_max) + " into a whole number of layers");
    }
  }
  if (LayersIn(p.l_max, p.l_min) > kMaxLayersPerSlab + 0.5) {
    return Status::InvalidArgument(fmt::format(
        "L_max {} / L_min {} is {:.0f} layers per slab; at most {} are supported", In(p.l_max),
        InPrecise(p.l_min), LayersIn(p.l_max, p.l_min), kMaxLayersPerSlab));
  }
  if (p.thicknesses.size() > kMaxThicknesses) {
    return Status::InvalidArgument("at most " + std::to_string(kMaxThicknesses) +
                                   " calibrated thicknesses are supported");
  }
  if (LayersIn(p.l_max, p.uniform_thickness) > kMaxLayersPerSlab + 0.5) {
    return Status::InvalidArgument(fmt::format(
        "the uniform thickness {} cuts L_max {} into {:.0f} layers; at most {} layers per slab "
        "are supported (a uniform thickness of at least {})",
        InPrecise(p.uniform_thickness), In(p.l_max), LayersIn(p.l_max, p.uniform_thickness),
        kMaxLayersPerSlab, InPrecise(p.l_max / kMaxLayersPerSlab)));
  }
  if (!Divides(p.uniform_thickness, p.l_max)) {
    return Status::InvalidArgument("the uniform thickness " + In(p.uniform_thickness) +
                                   " does not divide L_max " + In(p.l_max));
  }
  return Status::Ok();
}

Status ValidateForBuildHeight(const SlicingParameters& p, Length height) {
  const Length thinnest = std::min(p.l_min, p.uniform_thickness);
  const double layers = std::ceil(height / thinnest - 1e-9);
  if (!(layers <= static_cast<double>(kMaxLayersInBuild))) {
    return Status::InvalidArgument(fmt::format(
        "the build is {} tall, which is {:.0f} layers of {}; at most {} layers are supported: "
        "the thinnest layer must be at least {} for this build",
        In(height), layers, InPrecise(thinnest), kMaxLayersInBuild,
        InPrecise(height / static_cast<double>(kMaxLayersInBuild))));
  }
  return Status::Ok();
}

}  // namespace fdm::slicer
