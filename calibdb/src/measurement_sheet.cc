#include "fdm/calibdb/measurement_sheet.h"

#include <charconv>
#include <cmath>
#include <optional>

#include <fmt/format.h>

#include "csv_tokenizer.h"
#include "fdm/common/utf8.h"

namespace fdm::calibdb {
namespace {

constexpr double kMm3PerIn3 = kMillimetresPerInch * kMillimetresPerInch * kMillimetresPerInch;

// A column: which quantity and the factor to millimetres (or mm^3/s).
struct Column {
  std::string quantity;  // thickness, flow, width, z, position, quality
  double to_mm = 1.0;
};

Result<Column> ParseColumn(const std::string& name) {
  for (const char* q : {"position", "quality"}) {
    if (name == q) return Column{q, 1.0};
  }
  for (const char* q : {"thickness", "width", "z"}) {
    const std::string base = std::string(q) + "_";
    if (name == base + "in") return Column{q, kMillimetresPerInch};
    if (name == base + "mm") return Column{q, 1.0};
    if (name == q) {
      return Status::DataError("column '" + name + "' needs its unit: " + base + "in or " + base +
                               "mm");
    }
  }
  if (name == "flow_mm3_per_s") return Column{"flow", 1.0};
  if (name == "flow_in3_per_s") return Column{"flow", kMm3PerIn3};
  if (name == "flow") {
    return Status::DataError("column 'flow' needs its unit: flow_mm3_per_s or flow_in3_per_s");
  }
  return Status::DataError("unknown column '" + name +
                           "' (thickness_in|mm, flow_mm3_per_s|in3_per_s, width_in|mm, z_in|mm, "
                           "position, quality)");
}

std::optional<double> Number(const std::string& text) {
  double v = 0.0;
  auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (text.empty() || ec != std::errc() || end != text.data() + text.size() || !std::isfinite(v)) {
    return std::nullopt;
  }
  return v;
}

}  // namespace

Result<std::vector<SheetRow>> ParseMeasurementSheet(std::string_view text,
                                                    const std::string& file) {
  Result<std::vector<CsvRecord>> records = TokenizeCsv(SkipUtf8Bom(text));
  if (!records) return records.error().WithContext(file);
  if (records->empty()) return Status::DataError(file + ": the sheet has no header and no rows");
  const CsvRecord& header = records->front();
  std::vector<Column> columns;
  for (const std::string& name : header.fields) {
    Result<Column> c = ParseColumn(name);
    if (!c)
      return Status::DataError(
          fmt::format("{}: line {}: {}", file, header.line, c.error().message()));
    for (const Column& seen : columns) {
      if (seen.quantity == c->quantity) {
        return Status::DataError(
            fmt::format("{}: line {}: two columns for {}", file, header.line, c->quantity));
      }
    }
    columns.push_back(*c);
  }
  for (const char* q : {"thickness", "flow", "width"}) {
    bool found = false;
    for (const Column& c : columns) found = found || c.quantity == q;
    if (!found) {
      return Status::DataError(
          fmt::format("{}: line {}: the header has no {} column", file, header.line, q));
    }
  }
  if (records->size() - 1 > kMaxSheetRows) {
    return Status::DataError(fmt::format("{}: {} rows, more than the {} a sheet may hold", file,
                                         records->size() - 1, kMaxSheetRows));
  }
  std::vector<SheetRow> rows;
  std::vector<std::string> errors;
  for (size_t r = 1; r < records->size() && errors.size() < kMaxSheetErrors; ++r) {
    const CsvRecord& rec = (*records)[r];
    SheetRow row;
    row.line = rec.line;
    std::string error;
    if (rec.fields.size() != columns.size()) {
      error = fmt::format("{} fields, the header has {}", rec.fields.size(), columns.size());
    }
    for (size_t i = 0; error.empty() && i < columns.size(); ++i) {
      const Column& c = columns[i];
      const std::string& v = rec.fields[i];
      Measurement& m = row.measurement;
      if (c.quantity == "position") {
        m.position = v;
        continue;
      }
      if (c.quantity == "quality") {
        m.quality = v;
        continue;
      }
      if (v.empty() && c.quantity == "z") continue;
      const std::optional<double> x = Number(v);
      if (!x) {
        error = v.empty() ? c.quantity + " is empty (fill it in, or delete the row)"
                          : fmt::format("{} '{}' is not a number", c.quantity, v);
        break;
      }
      const double mm = *x * c.to_mm;
      if (c.quantity == "thickness") m.thickness = Length::Mm(mm);
      if (c.quantity == "width") m.width = Length::Mm(mm);
      if (c.quantity == "z") m.z = Length::Mm(mm);
      if (c.quantity == "flow") m.flow_mm3_per_s = mm;
    }
    if (error.empty()) {
      if (Result<Length> layer = BlockLayerFor(row.measurement.thickness); !layer) {
        error = layer.error().message();
      }
    }
    if (!error.empty()) {
      errors.push_back(fmt::format("{}: line {}: {}", file, rec.line, error));
      continue;
    }
    rows.push_back(std::move(row));
  }
  if (!errors.empty()) {
    std::string message = errors.front();
    for (size_t i = 1; i < errors.size(); ++i) message += "\n" + errors[i];
    if (errors.size() > 1)
      message += fmt::format("\n({} rows refused; nothing was added)", errors.size());
    return Status::DataError(message);
  }
  if (rows.empty()) return Status::DataError(file + ": the sheet has no measurements");
  return rows;
}

std::string FormatBlankSheet(const std::vector<PlannedRoad>& roads, LengthUnit unit,
                             const std::string& heading) {
  const bool in = unit == LengthUnit::kInch;
  const std::string u = in ? "in" : "mm";
  std::string out = "# " + heading + "\n";
  out += "# fill in width_" + u +
         " as measured; one row a road; leave the header as it is (it says the units)\n";
  out += fmt::format("thickness_{0},flow_{1},width_{0},z_{0},position,quality\n", u,
                     in ? "in3_per_s" : "mm3_per_s");
  for (const PlannedRoad& r : roads) {
    out += fmt::format("{:.6g},{:.6g},,{:.6g},band {} road {},\n", r.thickness.In(unit),
                       in ? r.flow_mm3_per_s / kMm3PerIn3 : r.flow_mm3_per_s, r.z.In(unit),
                       r.band + 1, FormatLength(r.width, unit, 3));
  }
  return out;
}

}  // namespace fdm::calibdb
