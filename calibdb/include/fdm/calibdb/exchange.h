// Export and import documents: one profile with the machine, material and nozzle it uses, its
// calibration runs with their measurements, and its fits with their curves. Two encodings, both
// in millimetres, degrees Celsius, mm/s and mm^3/s with the unit in every field name:
//
//   JSON  {"format": "fdm-calib", "version": 1, "machine": {...}, "material": {...},
//          "nozzle": {...}, "profile": {...}, "runs": [{..., "measurements": [...]}],
//          "fits": [{..., "curves": [{..., "knots": [...]}]}]}
//   CSV   one record a line, its kind first (format, machine, material, nozzle, profile, run,
//         measurement, fit, curve, knot); '#' starts a comment. A vendor table is entered as a
//         piecewise_log fit: a fit line, a curve line per thickness and its knot lines.
//
// The parsers are pure and accept any bytes: malformed input is a DataError naming the line (CSV)
// or the member (JSON) and the problem; every value is range-checked and every curve validated
// as FlowCurve does, so a parsed document can be stored as it is.
//
// Thread-safety: pure functions over value types.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "fdm/calibdb/records.h"
#include "fdm/common/result.h"

namespace fdm::calibdb {

struct ExchangeRun {
  CalibrationRun run;
  std::vector<Measurement> measurements;
};

struct ExchangeDocument {
  Machine machine;
  Material material;
  Nozzle nozzle;
  ProfileSpec profile;
  std::vector<ExchangeRun> runs;
  std::vector<FitRecord> fits;  // `active` marks the fit the source used
};

// What an import added and what it found already present.
struct ImportSummary {
  bool machine_added = false, material_added = false, nozzle_added = false;
  bool profile_added = false;
  int runs_added = 0, runs_skipped = 0;
  int measurements_added = 0;
  int withdrawals_added = 0;
  int fits_added = 0, fits_skipped = 0;
};

enum class ExchangeFormat { kJson, kCsv };

// Parses "json" or "csv".
Result<ExchangeFormat> ParseExchangeFormat(std::string_view text);

// Parses a document; the format is JSON when the first non-blank byte is '{', CSV otherwise.
// `source` names the input in messages.
Result<ExchangeDocument> ParseExchange(std::string_view text, std::string_view source);
Result<ExchangeDocument> ParseExchangeJson(std::string_view text, std::string_view source);
Result<ExchangeDocument> ParseExchangeCsv(std::string_view text, std::string_view source);

// Writes a document. Parsing what these write gives the document back (JSON to 10 significant
// digits, CSV exactly).
std::string FormatExchangeJson(const ExchangeDocument& document);
std::string FormatExchangeCsv(const ExchangeDocument& document);

}  // namespace fdm::calibdb
