#include "csv_tokenizer.h"

namespace fdm::calibdb {

Result<std::vector<CsvRecord>> TokenizeCsv(std::string_view s) {
  std::vector<CsvRecord> records;
  size_t i = 0;
  int line = 1;
  auto fail = [&](int at, const std::string& what) {
    return Status::DataError("line " + std::to_string(at) + ": " + what);
  };
  while (i < s.size()) {
    // Comments and blank lines.
    if (s[i] == '#' || s[i] == '\n' || (s[i] == '\r' && i + 1 < s.size() && s[i + 1] == '\n')) {
      while (i < s.size() && s[i] != '\n') ++i;
      ++i;
      ++line;
      continue;
    }
    CsvRecord rec;
    rec.line = line;
    for (;;) {
      std::string field;
      if (i < s.size() && s[i] == '"') {
        ++i;
        for (;;) {
          if (i >= s.size()) return fail(rec.line, "a quoted field is not closed");
          if (s[i] == '"') {
            if (i + 1 < s.size() && s[i + 1] == '"') {
              field += '"';
              i += 2;
              continue;
            }
            ++i;
            break;
          }
          if (s[i] == '\n') ++line;
          field += s[i++];
        }
        if (i < s.size() && s[i] != ',' && s[i] != '\n' && s[i] != '\r') {
          return fail(line, "unexpected text after a closing quote");
        }
      } else {
        while (i < s.size() && s[i] != ',' && s[i] != '\n' && s[i] != '\r') {
          if (s[i] == '"') return fail(line, "a quote inside an unquoted field");
          field += s[i++];
        }
      }
      rec.fields.push_back(std::move(field));
      if (rec.fields.size() > kMaxCsvFields) return fail(rec.line, "too many fields");
      if (i < s.size() && s[i] == ',') {
        ++i;
        continue;
      }
      if (i < s.size() && s[i] == '\r') {
        if (i + 1 < s.size() && s[i + 1] == '\n') {
          ++i;
        } else {
          return fail(line, "a carriage return outside a quoted field");
        }
      }
      if (i < s.size() && s[i] == '\n') {
        ++i;
        ++line;
      }
      break;
    }
    records.push_back(std::move(rec));
  }
  return records;
}

}  // namespace fdm::calibdb
