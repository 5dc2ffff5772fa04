// Range checks shared by the database and the import parsers, so that a value is refused with
// the same message whichever way it arrives. Each returns InvalidArgument naming the value, its
// unit and the allowed range or physical floor; the import parsers turn that into a DataError
// naming the line or member.
//
// Thread-safety: pure functions.
#pragma once

#include <string_view>

#include "fdm/calibdb/records.h"
#include "fdm/common/status.h"

namespace fdm::calibdb {

// Physical floors. Below them a value is not a measurement but a slip (a unit or an exponent
// typed wrong): no T12-class nozzle lays or a caliper reads a road narrower than 0.05 mm, a
// layer thinner than 0.01 mm, or a flow below 0.001 mm^3/s (a 0.05 mm road of 0.01 mm at
// 2 mm/s). A value that passed once would make every later fit of its profile fail, so they are
// refused at the door, by the library and by import alike.
inline constexpr double kMinRoadWidthMm = 0.05;     // measured widths, nozzle and curve widths
inline constexpr double kMinLayerMm = 0.01;         // layer thicknesses, nozzle layer limits
inline constexpr double kMinFlowMm3PerS = 0.001;    // commanded flows, curve knots
inline constexpr double kMinTipDiameterMm = 0.05;   // nozzle tips
inline constexpr double kMinEnvelopeMm = 1.0;       // a build envelope side
inline constexpr double kMinHeadSpeedMmPerS = 0.1;  // profiles

// A name: 1 to 64 of letters, digits, '.', '_' and '-'.
Status CheckName(std::string_view what, std::string_view name);
// Free text: valid UTF-8, at most `max_bytes`, no control characters but tab and newline.
Status CheckText(std::string_view what, std::string_view text, size_t max_bytes = 4000);
// "YYYY-MM-DDTHH:MM:SSZ".
Status CheckTimestamp(std::string_view what, std::string_view text);
// An identifier kept across export and import: 1 to 64 of letters, digits, '-' and '_'.
Status CheckUid(std::string_view what, std::string_view uid);

Status CheckMachine(const Machine& machine);
Status CheckMaterial(const Material& material);
Status CheckNozzle(const Nozzle& nozzle);
// The profile's own values, and its temperatures against `machine`'s limits.
Status CheckProfile(const ProfileSpec& spec, const Machine& machine);
// A measurement's values: thickness one of the calibration block's and inside `nozzle`'s layer
// range, flow and width finite, at or above their floors and below the database's hard limits,
// z inside the block, text fields within their limits. Timestamps and operator are checked when
// not empty, and so is a withdrawal (time, operator and reason all required).
Status CheckMeasurement(const Measurement& m, const Nozzle& nozzle);
// A road width a gauge can read on a road `nozzle` laid: not narrower than the tip's bore or the
// layer (a road is at least as wide as it is tall), not wider than kMaxWidthPerVendorMax times
// the vendor's widest road. Checked when a measurement is entered, not on import (older exports
// hold what was accepted then).
inline constexpr double kMaxWidthPerVendorMax = 3.0;
Status CheckMeasuredWidth(const Measurement& m, const Nozzle& nozzle);
// A curve's width range and knots against the floors.
Status CheckCurveFloors(const FlowCurve& curve);

}  // namespace fdm::calibdb
