// Range checks shared by the database and the import parsers, so that a value is refused with
// the same message whichever way it arrives. Each returns InvalidArgument naming the value, its
// unit and the allowed range.
//
// Thread-safety: pure functions.
#pragma once

#include <string_view>

#include "fdm/calibdb/records.h"
#include "fdm/common/status.h"

namespace fdm::calibdb {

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
// range, flow and width positive and finite and below the database's hard limits, z inside the
// block, text fields within their limits. Timestamps and operator are checked when not empty.
Status CheckMeasurement(const Measurement& m, const Nozzle& nozzle);

}  // namespace fdm::calibdb
