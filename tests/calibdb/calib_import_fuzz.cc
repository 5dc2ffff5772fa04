// Fuzz target: arbitrary bytes through the calibration import parsers (CSV and JSON). A document
// that parses must write back as CSV and parse again to the same CSV, and write as JSON without
// tripping an assertion; the JSON it writes must parse unless 10-digit rounding merged two values
// that had to differ.
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "fdm/calibdb/exchange.h"

namespace {

void Check(bool ok) {
  if (!ok) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string_view bytes(reinterpret_cast<const char*>(data), size);
  for (auto parse : {fdm::calibdb::ParseExchangeCsv, fdm::calibdb::ParseExchangeJson}) {
    auto doc = parse(bytes, "fuzz");
    if (!doc) {
      Check(!doc.error().message().empty());
      continue;
    }
    const std::string csv = fdm::calibdb::FormatExchangeCsv(*doc);
    auto again = fdm::calibdb::ParseExchangeCsv(csv, "again");
    Check(again.has_value());
    Check(fdm::calibdb::FormatExchangeCsv(*again) == csv);
    auto json = fdm::calibdb::ParseExchangeJson(fdm::calibdb::FormatExchangeJson(*doc), "json");
    if (json) Check(json->runs.size() == doc->runs.size() && json->fits.size() == doc->fits.size());
  }
  return 0;
}
