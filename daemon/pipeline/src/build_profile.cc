#include "fdm/pipeline/build_profile.h"

#include <fmt/format.h>

#include <cmath>

namespace fdm::pipeline {
namespace {

Status InRange(double v, double lo, double hi, std::string_view what, std::string_view unit) {
  if (std::isfinite(v) && v >= lo && v <= hi) return Status::Ok();
  return Status::InvalidArgument(
      fmt::format("{} {} {}: give {} to {} {}", what, v, unit, lo, hi, unit));
}

}  // namespace

Status Validate(const BuildProfile& p) {
  const MachineLimits& m = p.limits;
  FDM_RETURN_IF_ERROR(InRange(p.liquefier_c, 0, 500, "liquefier temperature", "C"));
  FDM_RETURN_IF_ERROR(InRange(p.chamber_c, 0, 200, "chamber temperature", "C"));
  FDM_RETURN_IF_ERROR(InRange(p.filament_diameter.mm(), 0.1, 10, "filament diameter", "mm"));
  FDM_RETURN_IF_ERROR(InRange(m.travel_speed_mm_s, 0.1, 6553, "travel speed", "mm/s"));
  FDM_RETURN_IF_ERROR(InRange(m.xy_acceleration_mm_s2, 1, 1e6, "head acceleration", "mm/s2"));
  FDM_RETURN_IF_ERROR(InRange(m.junction_deviation_mm, 0, 10, "junction deviation", "mm"));
  FDM_RETURN_IF_ERROR(InRange(m.z_speed_mm_s, 0.01, 1000, "platform speed", "mm/s"));
  FDM_RETURN_IF_ERROR(InRange(m.z_acceleration_mm_s2, 0.01, 1e5, "platform acceleration", "mm/s2"));
  FDM_RETURN_IF_ERROR(InRange(m.z_settle_s, 0, 60, "settle time per z step", "s"));
  FDM_RETURN_IF_ERROR(InRange(m.home_s, 0, 600, "homing time", "s"));
  FDM_RETURN_IF_ERROR(InRange(m.ambient_c, -40, 100, "ambient temperature", "C"));
  FDM_RETURN_IF_ERROR(
      InRange(m.liquefier_heating_c_per_s, 0.001, 100, "liquefier heating rate", "C/s"));
  FDM_RETURN_IF_ERROR(
      InRange(m.chamber_heating_c_per_s, 0.001, 100, "chamber heating rate", "C/s"));
  return roads::Validate(p.roads);
}

}  // namespace fdm::pipeline
