#include "fdm/slicer/slicing_parameters.h"

#include <cmath>

namespace fdm::slicer {
namespace {

std::string In(Length l) { return FormatLength(l, LengthUnit::kInch, 5); }

constexpr int kMaxLayersPerSlab = 64;
constexpr size_t kMaxThicknesses = 8;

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
  }
  return "unknown";
}

Result<SlicingMethod> ParseSlicingMethod(std::string_view text) {
  if (text == "uniform") return SlicingMethod::kUniform;
  if (text == "conventional") return SlicingMethod::kConventional;
  if (text == "local") return SlicingMethod::kLocal;
  return Status::InvalidArgument("unknown slicing method '" + std::string(text) +
                                 "' (uniform, conventional or local)");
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
  if (LayersPerSlab(p, p.l_min) > kMaxLayersPerSlab) {
    return Status::InvalidArgument("L_max " + In(p.l_max) + " / L_min " + In(p.l_min) + " is " +
                                   std::to_string(LayersPerSlab(p, p.l_min)) +
                                   " layers per slab; at most " +
                                   std::to_string(kMaxLayersPerSlab) + " are supported");
  }
  if (p.thicknesses.size() > kMaxThicknesses) {
    return Status::InvalidArgument("at most " + std::to_string(kMaxThicknesses) +
                                   " calibrated thicknesses are supported");
  }
  if (!Divides(p.uniform_thickness, p.l_max)) {
    return Status::InvalidArgument("the uniform thickness " + In(p.uniform_thickness) +
                                   " does not divide L_max " + In(p.l_max));
  }
  return Status::Ok();
}

}  // namespace fdm::slicer
