#include "validate.h"

#include <cmath>
#include <string>

#include <fmt/format.h>

#include "fdm/calibdb/calibration_block.h"
#include "fdm/calibdb/fitting.h"
#include "fdm/common/utf8.h"

namespace fdm::calibdb {
namespace {

std::string Num(double x) { return fmt::format("{:g}", x); }

// `value` finite, at least `floor` and at most `max`, in `unit` ("mm", "mm3/s").
Status CheckFloored(std::string_view what, double value, double floor, double max,
                    std::string_view unit) {
  if (std::isfinite(value) && value >= floor && value <= max) return Status::Ok();
  if (std::isfinite(value) && value > 0 && value < floor) {
    // The value as written (shortest round trip): a denormal shows as the 1e-320 it was.
    return Status::InvalidArgument(fmt::format("{} {} {} is below the physical floor of {:g} {}",
                                               what, value, unit, floor, unit));
  }
  return Status::InvalidArgument(
      fmt::format("{} {} {} is out of range: it must be from {:g} to {:g} {}", what, value, unit,
                  floor, max, unit));
}

// value in (lo, hi] when !lo_inclusive, [lo, hi] otherwise.
Status CheckRange(std::string_view what, double value, double lo, double hi, bool lo_inclusive,
                  std::string_view unit) {
  const bool ok = std::isfinite(value) && (lo_inclusive ? value >= lo : value > lo) && value <= hi;
  if (ok) return Status::Ok();
  std::string range = lo_inclusive ? "from " + Num(lo) : "above " + Num(lo);
  return Status::InvalidArgument(std::string(what) + " " + Num(value) + std::string(unit) +
                                 " is out of range: it must be " + range + " to " + Num(hi) +
                                 std::string(unit));
}

Status CheckLength(std::string_view what, Length value, double floor_mm, double max_mm) {
  return CheckFloored(what, value.mm(), floor_mm, max_mm, "mm");
}

}  // namespace

Status CheckName(std::string_view what, std::string_view name) {
  bool ok = !name.empty() && name.size() <= 64;
  for (char c : name) {
    ok = ok && ((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                c == '.' || c == '_' || c == '-');
  }
  if (ok) return Status::Ok();
  return Status::InvalidArgument(std::string(what) + " '" + std::string(name.substr(0, 80)) +
                                 "' is not a valid name (1 to 64 letters, digits, '.', '_', '-')");
}

Status CheckText(std::string_view what, std::string_view text, size_t max_bytes) {
  if (text.size() > max_bytes) {
    return Status::InvalidArgument(std::string(what) + " is longer than " +
                                   std::to_string(max_bytes) + " bytes");
  }
  if (!IsValidUtf8(text)) return Status::InvalidArgument(std::string(what) + " is not UTF-8");
  for (char c : text) {
    if (static_cast<unsigned char>(c) < 0x20 && c != '\t' && c != '\n') {
      return Status::InvalidArgument(std::string(what) + " contains a control character");
    }
  }
  return Status::Ok();
}

Status CheckTimestamp(std::string_view what, std::string_view t) {
  // YYYY-MM-DDTHH:MM:SSZ
  static constexpr std::string_view kShape = "dddd-dd-ddTdd:dd:ddZ";
  bool ok = t.size() == kShape.size();
  for (size_t i = 0; ok && i < t.size(); ++i) {
    ok = kShape[i] == 'd' ? (t[i] >= '0' && t[i] <= '9') : t[i] == kShape[i];
  }
  if (ok) return Status::Ok();
  return Status::InvalidArgument(std::string(what) + " '" + std::string(t.substr(0, 40)) +
                                 "' is not a UTC time written as YYYY-MM-DDTHH:MM:SSZ");
}

Status CheckUid(std::string_view what, std::string_view uid) {
  bool ok = !uid.empty() && uid.size() <= 64;
  for (char c : uid) {
    ok = ok && ((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                c == '-' || c == '_');
  }
  if (ok) return Status::Ok();
  return Status::InvalidArgument(std::string(what) + " '" + std::string(uid.substr(0, 80)) +
                                 "' is not a valid uid (1 to 64 letters, digits, '-', '_')");
}

Status CheckMachine(const Machine& m) {
  FDM_RETURN_IF_ERROR(CheckName("machine name", m.name));
  FDM_RETURN_IF_ERROR(CheckText("machine model", m.model, 200));
  FDM_RETURN_IF_ERROR(CheckLength("build envelope x", m.envelope_x, kMinEnvelopeMm, 5000));
  FDM_RETURN_IF_ERROR(CheckLength("build envelope y", m.envelope_y, kMinEnvelopeMm, 5000));
  FDM_RETURN_IF_ERROR(CheckLength("build envelope z", m.envelope_z, kMinEnvelopeMm, 5000));
  FDM_RETURN_IF_ERROR(
      CheckRange("maximum liquefier temperature", m.max_liquefier_c, 0, 500, false, " C"));
  return CheckRange("maximum chamber temperature", m.max_chamber_c, 0, 200, true, " C");
}

Status CheckMaterial(const Material& m) {
  FDM_RETURN_IF_ERROR(CheckName("material name", m.name));
  return CheckText("material description", m.description, 200);
}

Status CheckNozzle(const Nozzle& n) {
  FDM_RETURN_IF_ERROR(CheckName("nozzle name", n.name));
  FDM_RETURN_IF_ERROR(CheckLength("nozzle tip diameter", n.tip_diameter, kMinTipDiameterMm, 5));
  FDM_RETURN_IF_ERROR(CheckLength("nozzle minimum layer", n.min_layer, kMinLayerMm, 5));
  FDM_RETURN_IF_ERROR(CheckLength("nozzle maximum layer", n.max_layer, kMinLayerMm, 5));
  FDM_RETURN_IF_ERROR(
      CheckLength("nozzle minimum road width", n.min_road_width, kMinRoadWidthMm, 20));
  FDM_RETURN_IF_ERROR(
      CheckLength("nozzle maximum road width", n.max_road_width, kMinRoadWidthMm, 20));
  if (!(n.max_layer.mm() > n.min_layer.mm())) {
    return Status::InvalidArgument("nozzle '" + n.name +
                                   "': the maximum layer must be above the minimum");
  }
  if (!(n.max_road_width.mm() > n.min_road_width.mm())) {
    return Status::InvalidArgument("nozzle '" + n.name +
                                   "': the maximum road width must be above the minimum");
  }
  return Status::Ok();
}

Status CheckProfile(const ProfileSpec& p, const Machine& machine) {
  FDM_RETURN_IF_ERROR(CheckName("profile name", p.name));
  FDM_RETURN_IF_ERROR(
      CheckRange("liquefier temperature", p.liquefier_c, 0, machine.max_liquefier_c, false, " C"));
  FDM_RETURN_IF_ERROR(
      CheckRange("chamber temperature", p.chamber_c, 0, machine.max_chamber_c, true, " C"));
  return CheckFloored("head speed", p.head_speed_mm_per_s, kMinHeadSpeedMmPerS, 1000, "mm/s");
}

Status CheckMeasurement(const Measurement& m, const Nozzle& nozzle) {
  FDM_RETURN_IF_ERROR(BlockLayerFor(m.thickness));
  if (m.thickness.mm() < nozzle.min_layer.mm() - kSameThicknessMm ||
      m.thickness.mm() > nozzle.max_layer.mm() + kSameThicknessMm) {
    return Status::InvalidArgument("layer thickness " + DescribeLength(m.thickness) +
                                   " is outside nozzle '" + nozzle.name + "''s range " +
                                   DescribeLength(nozzle.min_layer) + " to " +
                                   DescribeLength(nozzle.max_layer));
  }
  FDM_RETURN_IF_ERROR(CheckFloored("flow rate", m.flow_mm3_per_s, kMinFlowMm3PerS, 1000, "mm3/s"));
  FDM_RETURN_IF_ERROR(CheckLength("road width", m.width, kMinRoadWidthMm, 20));
  if (m.z && !(std::isfinite(m.z->mm()) && m.z->mm() >= 0 &&
               m.z->mm() <= MakeCalibrationBlockPlan({}).size_z.mm() + kSameThicknessMm)) {
    return Status::InvalidArgument("height " + DescribeLength(*m.z) +
                                   " is not on the calibration block (0 to 0.72in)");
  }
  FDM_RETURN_IF_ERROR(CheckText("position", m.position, 200));
  FDM_RETURN_IF_ERROR(CheckText("quality remark", m.quality, 1000));
  if (!m.measured_at.empty()) FDM_RETURN_IF_ERROR(CheckTimestamp("measured at", m.measured_at));
  if (!m.operator_name.empty()) FDM_RETURN_IF_ERROR(CheckText("operator", m.operator_name, 100));
  if (m.withdrawal) {
    FDM_RETURN_IF_ERROR(CheckTimestamp("withdrawn at", m.withdrawal->at));
    if (m.withdrawal->operator_name.empty() || m.withdrawal->reason.empty()) {
      return Status::InvalidArgument("a withdrawal needs its operator and reason");
    }
    FDM_RETURN_IF_ERROR(CheckText("withdrawal operator", m.withdrawal->operator_name, 100));
    FDM_RETURN_IF_ERROR(CheckText("withdrawal reason", m.withdrawal->reason, 1000));
  }
  return Status::Ok();
}

Status CheckMeasuredWidth(const Measurement& m, const Nozzle& nozzle) {
  const double w = m.width.mm();
  if (w < nozzle.tip_diameter.mm()) {
    return Status::InvalidArgument("road width " + DescribeLength(m.width) +
                                   " is narrower than nozzle '" + nozzle.name + "''s bore " +
                                   DescribeLength(nozzle.tip_diameter) +
                                   ": no road is laid narrower than its tip");
  }
  if (w < m.thickness.mm()) {
    return Status::InvalidArgument("road width " + DescribeLength(m.width) +
                                   " is narrower than its layer " + DescribeLength(m.thickness) +
                                   ": a road is at least as wide as it is tall");
  }
  const Length max = Length::Mm(kMaxWidthPerVendorMax * nozzle.max_road_width.mm());
  if (w > max.mm()) {
    return Status::InvalidArgument(fmt::format(
        "road width {} is wider than {:g} times nozzle '{}''s widest road ({}): a unit or a "
        "digit typed wrong?",
        DescribeLength(m.width), kMaxWidthPerVendorMax, nozzle.name, DescribeLength(max)));
  }
  return Status::Ok();
}

Status CheckCurveFloors(const FlowCurve& curve) {
  FDM_RETURN_IF_ERROR(CheckLength("curve minimum width", curve.min_width(), kMinRoadWidthMm, 20));
  for (const FlowKnot& k : curve.knots()) {
    FDM_RETURN_IF_ERROR(
        CheckFloored("knot flow rate", k.flow_mm3_per_s, kMinFlowMm3PerS, 1000, "mm3/s"));
    FDM_RETURN_IF_ERROR(CheckFloored("knot road width", k.width_mm, kMinRoadWidthMm, 20, "mm"));
  }
  return Status::Ok();
}

}  // namespace fdm::calibdb
