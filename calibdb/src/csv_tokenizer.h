// A CSV tokenizer (RFC 4180 quoting) for the import documents: records of fields with the line
// each starts on. Lines starting with '#' and blank lines are skipped; CRLF is accepted. Any bytes
// are accepted: a quote left open, text after a closing quote, a bare carriage return or more
// than kMaxCsvFields fields is a DataError naming the line.
//
// Thread-safety: pure function.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "fdm/common/result.h"

namespace fdm::calibdb {

inline constexpr size_t kMaxCsvFields = 64;

struct CsvRecord {
  int line = 0;  // 1-based, where the record starts
  std::vector<std::string> fields;
};

Result<std::vector<CsvRecord>> TokenizeCsv(std::string_view text);

}  // namespace fdm::calibdb
