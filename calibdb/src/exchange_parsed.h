// The import parsers' shared middle: a document as read (CSV or JSON), before its curves are
// built, and Assemble, which checks every value and builds the curves, so that a document that
// passes can be stored as it is.
//
// Thread-safety: pure functions over value types.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "fdm/calibdb/exchange.h"

namespace fdm::calibdb {

inline constexpr std::string_view kExchangeFormatName = "fdm-calib";
inline constexpr int kExchangeFormatVersion = 1;

// A curve as read, before the profile's head speed turns it into a FlowCurve.
struct RawCurve {
  std::string where;
  double h_mm = 0, min_w = 0, max_w = 0;
  std::optional<ContinuousCoefficients> coefficients;
  std::vector<FlowKnot> knots;
  std::optional<double> rms, max_abs;
  int64_t points = 0;
};

struct RawFit {
  std::string where;
  FitRecord fit;  // without curves
  std::vector<RawCurve> curves;
};

struct ParsedDocument {
  ExchangeDocument doc;
  std::vector<std::string> run_where;  // per run, where it was read
  std::vector<std::vector<std::string>> measurement_where;
  std::vector<RawFit> fits;
};

// `s` as a DataError "source: where: message".
Status BadInput(std::string_view source, std::string_view where, const Status& s);

// Checks everything (values, floors, uids, duplicates) and builds the curves. DataError naming
// `source` and where the bad value was read.
Result<ExchangeDocument> Assemble(ParsedDocument p, std::string_view source);

}  // namespace fdm::calibdb
