// A measurement sheet: the CSV an operator fills in at the gauge, one row a measured road, and
// the blank sheet printed for a run's block. The header names each column with its unit:
//
//     thickness_in,flow_mm3_per_s,width_in,z_in,position,quality
//
// thickness, flow and width are required; z, position and quality optional. Lengths are `_in` or
// `_mm`, flows `_mm3_per_s` or `_in3_per_s`; a column without its unit is refused. Lines starting
// with '#' and blank lines are skipped, a UTF-8 byte-order mark is accepted, quoting is RFC 4180.
// Parsing is all or nothing: every bad row is reported (up to kMaxSheetErrors), each as
// "FILE: line N: ...", and no measurement is returned.
//
// Thread-safety: pure functions.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "fdm/calibdb/calibration_block.h"
#include "fdm/calibdb/records.h"
#include "fdm/common/result.h"

namespace fdm::calibdb {

inline constexpr size_t kMaxSheetRows = 10000;
inline constexpr size_t kMaxSheetErrors = 20;

struct SheetRow {
  int line = 0;  // where the row is in the file, 1-based
  Measurement measurement;
};

// Parses a filled-in sheet. DataError naming `file`, the line and the problem.
Result<std::vector<SheetRow>> ParseMeasurementSheet(std::string_view text, const std::string& file);

// One road of the block plan: the flow to command for a road of `width` at `thickness`.
struct PlannedRoad {
  Length thickness;
  Length width;
  double flow_mm3_per_s = 0.0;
  Length z;  // the middle of the band
  int band = 0;
};

// A blank sheet for `roads` in `unit` (lengths; flows in mm^3/s for mm, in^3/s for inches):
// comment lines naming the run, then one row a road with its thickness, commanded flow, z and
// position filled in and the width left for the gauge.
std::string FormatBlankSheet(const std::vector<PlannedRoad>& roads, LengthUnit unit,
                             const std::string& heading);

}  // namespace fdm::calibdb
