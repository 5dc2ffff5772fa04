// The CSV encoding of export documents: one record a line, its kind first.
#include <charconv>
#include <cmath>
#include <map>
#include <set>

#include <fmt/format.h>

#include "csv_tokenizer.h"
#include "exchange_parsed.h"
#include "fdm/common/utf8.h"

namespace fdm::calibdb {
namespace {

// Reads the fields of one record; every failure names its line.
class CsvReader {
 public:
  CsvReader(const CsvRecord& r) : r_(r) {}  // NOLINT(google-explicit-constructor)

  Status Fields(size_t n) const {
    if (r_.fields.size() == n) return Status::Ok();
    return Fail(r_.fields[0] + " needs " + std::to_string(n) + " fields, has " +
                std::to_string(r_.fields.size()));
  }
  const std::string& Str(size_t i) const { return r_.fields[i]; }
  Status Num(size_t i, double& out) const {
    const std::string& f = r_.fields[i];
    auto [end, ec] = std::from_chars(f.data(), f.data() + f.size(), out);
    if (f.empty() || ec != std::errc() || end != f.data() + f.size() || !std::isfinite(out)) {
      return Fail("field " + std::to_string(i + 1) + " ('" + f.substr(0, 40) +
                  "') is not a number");
    }
    return Status::Ok();
  }
  Status OptNum(size_t i, std::optional<double>& out) const {
    if (r_.fields[i].empty()) return Status::Ok();
    double x = 0;
    FDM_RETURN_IF_ERROR(Num(i, x));
    out = x;
    return Status::Ok();
  }
  Status Len(size_t i, Length& out) const {
    double mm = 0;
    FDM_RETURN_IF_ERROR(Num(i, mm));
    out = Length::Mm(mm);
    return Status::Ok();
  }
  Status Int(size_t i, int64_t& out) const {
    const std::string& f = r_.fields[i];
    auto [end, ec] = std::from_chars(f.data(), f.data() + f.size(), out);
    if (f.empty() || ec != std::errc() || end != f.data() + f.size()) {
      return Fail("field " + std::to_string(i + 1) + " ('" + f.substr(0, 40) +
                  "') is not a whole number");
    }
    return Status::Ok();
  }
  template <typename T>
  Status Enum(size_t i, Result<T> (*parse)(std::string_view), T& out) const {
    Result<T> v = parse(r_.fields[i]);
    if (!v) return Fail(v.error().message());
    out = *v;
    return Status::Ok();
  }
  Status Fail(const std::string& what) const {
    return Status::DataError("line " + std::to_string(r_.line) + ": " + what);
  }
  std::string Where() const { return "line " + std::to_string(r_.line); }

 private:
  const CsvRecord& r_;
};

// What the CSV reader has seen so far.
struct CsvState {
  ParsedDocument& p;
  std::map<std::string, size_t> runs;  // uid to index in p.doc.runs
  std::map<std::string, size_t> fits;  // uid to index in p.fits
  std::set<std::string> seen;          // machine, material, nozzle, profile
};

// A 'machine' line.
Status ReadMachineLine(const CsvReader& r, CsvState& st) {
  ExchangeDocument& doc = st.p.doc;
  FDM_RETURN_IF_ERROR(r.Fields(8));
  Machine& m = doc.machine;
  m.name = r.Str(1);
  m.model = r.Str(2);
  FDM_RETURN_IF_ERROR(r.Len(3, m.envelope_x));
  FDM_RETURN_IF_ERROR(r.Len(4, m.envelope_y));
  FDM_RETURN_IF_ERROR(r.Len(5, m.envelope_z));
  FDM_RETURN_IF_ERROR(r.Num(6, m.max_liquefier_c));
  return r.Num(7, m.max_chamber_c);
}

// A 'material' line.
Status ReadMaterialLine(const CsvReader& r, CsvState& st) {
  ExchangeDocument& doc = st.p.doc;
  FDM_RETURN_IF_ERROR(r.Fields(3));
  doc.material.name = r.Str(1);
  doc.material.description = r.Str(2);
  return Status::Ok();
}

// A 'nozzle' line.
Status ReadNozzleLine(const CsvReader& r, CsvState& st) {
  ExchangeDocument& doc = st.p.doc;
  FDM_RETURN_IF_ERROR(r.Fields(7));
  Nozzle& n = doc.nozzle;
  n.name = r.Str(1);
  FDM_RETURN_IF_ERROR(r.Len(2, n.tip_diameter));
  FDM_RETURN_IF_ERROR(r.Len(3, n.min_layer));
  FDM_RETURN_IF_ERROR(r.Len(4, n.max_layer));
  FDM_RETURN_IF_ERROR(r.Len(5, n.min_road_width));
  return r.Len(6, n.max_road_width);
}

// A 'profile' line.
Status ReadProfileLine(const CsvReader& r, CsvState& st) {
  ExchangeDocument& doc = st.p.doc;
  FDM_RETURN_IF_ERROR(r.Fields(9));
  ProfileSpec& s = doc.profile;
  s.name = r.Str(1);
  s.machine = r.Str(2);
  s.material = r.Str(3);
  s.nozzle = r.Str(4);
  FDM_RETURN_IF_ERROR(r.Num(5, s.liquefier_c));
  FDM_RETURN_IF_ERROR(r.Num(6, s.chamber_c));
  FDM_RETURN_IF_ERROR(r.Num(7, s.head_speed_mm_per_s));
  return r.Enum(8, ParseBuildStyle, s.style);
}

// A 'run' line.
Status ReadRunLine(const CsvReader& r, CsvState& st) {
  ExchangeDocument& doc = st.p.doc;
  ParsedDocument& p = st.p;
  FDM_RETURN_IF_ERROR(r.Fields(9));
  ExchangeRun er;
  CalibrationRun& run = er.run;
  run.uid = r.Str(1);
  run.created_at = r.Str(2);
  run.operator_name = r.Str(3);
  FDM_RETURN_IF_ERROR(r.Num(4, run.parameters.liquefier_c));
  FDM_RETURN_IF_ERROR(r.Num(5, run.parameters.chamber_c));
  FDM_RETURN_IF_ERROR(r.Enum(6, ParseBuildStyle, run.parameters.style));
  FDM_RETURN_IF_ERROR(r.Enum(7, ParseFlowSetting, run.parameters.flow));
  run.notes = r.Str(8);
  if (!st.runs.emplace(run.uid, doc.runs.size()).second) return r.Fail("run " + run.uid + " twice");
  doc.runs.push_back(std::move(er));
  p.run_where.push_back(r.Where());
  p.measurement_where.emplace_back();
  return Status::Ok();
}

// A 'measurement' line.
Status ReadMeasurementLine(const CsvReader& r, CsvState& st) {
  ExchangeDocument& doc = st.p.doc;
  ParsedDocument& p = st.p;
  FDM_RETURN_IF_ERROR(r.Fields(10));
  auto it = st.runs.find(r.Str(1));
  if (it == st.runs.end()) {
    return r.Fail("the measurement names run '" + r.Str(1).substr(0, 64) +
                  "', which no earlier run line defines");
  }
  Measurement m;
  FDM_RETURN_IF_ERROR(r.Len(2, m.thickness));
  FDM_RETURN_IF_ERROR(r.Num(3, m.flow_mm3_per_s));
  FDM_RETURN_IF_ERROR(r.Len(4, m.width));
  m.position = r.Str(5);
  std::optional<double> z;
  FDM_RETURN_IF_ERROR(r.OptNum(6, z));
  if (z) m.z = Length::Mm(*z);
  m.quality = r.Str(7);
  m.measured_at = r.Str(8);
  m.operator_name = r.Str(9);
  doc.runs[it->second].measurements.push_back(std::move(m));
  p.measurement_where[it->second].push_back(r.Where());
  return Status::Ok();
}

// A 'withdrawal' line: run uid, the measurement's place in the run (from 1), when, who, why.
Status ReadWithdrawalLine(const CsvReader& r, CsvState& st) {
  ExchangeDocument& doc = st.p.doc;
  FDM_RETURN_IF_ERROR(r.Fields(6));
  auto it = st.runs.find(r.Str(1));
  int64_t place = 0;
  FDM_RETURN_IF_ERROR(r.Int(2, place));
  std::vector<Measurement>* ms = it == st.runs.end() ? nullptr : &doc.runs[it->second].measurements;
  if (!ms || place < 1 || place > static_cast<int64_t>(ms->size())) {
    return r.Fail("the withdrawal names measurement " + r.Str(2).substr(0, 20) + " of run '" +
                  r.Str(1).substr(0, 64) + "', which no earlier measurement line defines");
  }
  Measurement& m = (*ms)[static_cast<size_t>(place - 1)];
  if (m.withdrawal) return r.Fail("the measurement is withdrawn twice");
  m.withdrawal = Withdrawal{r.Str(3), r.Str(4), r.Str(5)};
  return Status::Ok();
}

// A 'fit' line.
Status ReadFitLine(const CsvReader& r, CsvState& st) {
  ParsedDocument& p = st.p;
  FDM_RETURN_IF_ERROR(r.Fields(11));
  RawFit rf;
  rf.where = r.Where();
  FitRecord& fit = rf.fit;
  fit.uid = r.Str(1);
  FDM_RETURN_IF_ERROR(r.Enum(2, ParseFlowModelKind, fit.model));
  FDM_RETURN_IF_ERROR(r.Enum(3, ParseFitOrigin, fit.origin));
  fit.created_at = r.Str(4);
  fit.operator_name = r.Str(5);
  fit.notes = r.Str(6);
  FDM_RETURN_IF_ERROR(r.OptNum(7, fit.rms_mm));
  FDM_RETURN_IF_ERROR(r.Int(8, fit.points));
  if (r.Str(9) != "yes" && r.Str(9) != "no") return r.Fail("active must be yes or no");
  fit.active = r.Str(9) == "yes";
  const std::string& uids = r.Str(10);
  for (size_t pos = 0; pos < uids.size();) {
    size_t end = uids.find(' ', pos);
    if (end == std::string::npos) end = uids.size();
    if (end > pos) fit.run_uids.push_back(uids.substr(pos, end - pos));
    pos = end + 1;
  }
  if (!st.fits.emplace(fit.uid, p.fits.size()).second) return r.Fail("fit " + fit.uid + " twice");
  p.fits.push_back(std::move(rf));
  return Status::Ok();
}

// A 'curve' line.
Status ReadCurveLine(const CsvReader& r, CsvState& st) {
  ParsedDocument& p = st.p;
  FDM_RETURN_IF_ERROR(r.Fields(12));
  auto it = st.fits.find(r.Str(1));
  if (it == st.fits.end()) {
    return r.Fail("the curve names fit '" + r.Str(1).substr(0, 64) +
                  "', which no earlier fit line defines");
  }
  RawCurve c;
  c.where = r.Where();
  FDM_RETURN_IF_ERROR(r.Num(2, c.h_mm));
  FDM_RETURN_IF_ERROR(r.Num(3, c.min_w));
  FDM_RETURN_IF_ERROR(r.Num(4, c.max_w));
  std::optional<double> k[4];
  for (size_t i = 0; i < 4; ++i) FDM_RETURN_IF_ERROR(r.OptNum(5 + i, k[i]));
  if (k[0] || k[1] || k[2] || k[3]) {
    if (!(k[0] && k[1] && k[2] && k[3])) {
      return r.Fail("a continuous curve needs all of k0, k1_per_mm, c0_mm and c1");
    }
    c.coefficients = ContinuousCoefficients{*k[0], *k[1], *k[2], *k[3]};
  }
  FDM_RETURN_IF_ERROR(r.OptNum(9, c.rms));
  FDM_RETURN_IF_ERROR(r.OptNum(10, c.max_abs));
  FDM_RETURN_IF_ERROR(r.Int(11, c.points));
  std::vector<RawCurve>& list = p.fits[it->second].curves;
  list.push_back(std::move(c));
  return Status::Ok();
}

// A 'knot' line.
Status ReadKnotLine(const CsvReader& r, CsvState& st) {
  ParsedDocument& p = st.p;
  FDM_RETURN_IF_ERROR(r.Fields(5));
  double h = 0;
  FDM_RETURN_IF_ERROR(r.Num(2, h));
  auto fit = st.fits.find(r.Str(1));
  RawCurve* curve = nullptr;
  if (fit != st.fits.end()) {
    for (RawCurve& c : p.fits[fit->second].curves) {
      if (std::fabs(c.h_mm - h) <= kSameThicknessMm) curve = &c;
    }
  }
  if (!curve) {
    return r.Fail("the knot names a fit and layer thickness that no earlier curve line has");
  }
  FlowKnot k;
  FDM_RETURN_IF_ERROR(r.Num(3, k.flow_mm3_per_s));
  FDM_RETURN_IF_ERROR(r.Num(4, k.width_mm));
  curve->knots.push_back(k);
  return Status::Ok();
}

Status ReadCsvRecord(const CsvReader& r, const std::string& kind, CsvState& st) {
  using Reader = Status (*)(const CsvReader&, CsvState&);
  static const std::map<std::string, Reader> kReaders = {
      {"machine", ReadMachineLine}, {"material", ReadMaterialLine},
      {"nozzle", ReadNozzleLine},   {"profile", ReadProfileLine},
      {"run", ReadRunLine},         {"measurement", ReadMeasurementLine},
      {"fit", ReadFitLine},         {"curve", ReadCurveLine},
      {"knot", ReadKnotLine},       {"withdrawal", ReadWithdrawalLine},
  };
  auto it = kReaders.find(kind);
  if (it == kReaders.end()) {
    return r.Fail("unknown record kind '" + kind.substr(0, 40) +
                  "' (format, machine, material, nozzle, profile, run, measurement, withdrawal, "
                  "fit, curve, knot)");
  }
  if (kind == "machine" || kind == "material" || kind == "nozzle" || kind == "profile") {
    if (!st.seen.insert(kind).second) return r.Fail("a second " + kind + " line");
  }
  return it->second(r, st);
}

std::string CsvField(std::string_view f) {
  bool quote = f.empty() ? false : (f.front() == ' ' || f.back() == ' ' || f.front() == '#');
  for (char c : f) quote = quote || c == ',' || c == '"' || c == '\n' || c == '\r';
  if (!quote) return std::string(f);
  std::string out = "\"";
  for (char c : f) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

std::string CsvNum(double x) { return fmt::format("{:.17g}", x); }

std::string CsvOpt(const std::optional<double>& x) { return x ? CsvNum(*x) : std::string(); }

void CsvLine(std::string& out, std::initializer_list<std::string> fields) {
  bool first = true;
  for (const std::string& f : fields) {
    if (!first) out += ',';
    out += first ? f : CsvField(f);
    first = false;
  }
  out += '\n';
}

}  // namespace

Result<ExchangeDocument> ParseExchangeCsv(std::string_view text, std::string_view source) {
  text = SkipUtf8Bom(text);
  if (text.empty()) return Status::DataError(std::string(source) + ": the file is empty");
  Result<std::vector<CsvRecord>> records = TokenizeCsv(text);
  if (!records) return records.error().WithContext(source);
  if (records->empty()) return Status::DataError(std::string(source) + ": no records");
  const CsvRecord& first = records->front();
  if (first.fields.size() != 3 || first.fields[0] != "format" ||
      first.fields[1] != kExchangeFormatName ||
      first.fields[2] != std::to_string(kExchangeFormatVersion)) {
    return Status::DataError(std::string(source) + ": line " + std::to_string(first.line) +
                             ": the first record must be 'format,fdm-calib,1'");
  }
  ParsedDocument p;
  CsvState st{p, {}, {}, {}};
  for (size_t i = 1; i < records->size(); ++i) {
    const CsvRecord& rec = (*records)[i];
    Status s = ReadCsvRecord(rec, rec.fields[0], st);
    if (!s.ok()) return s.WithContext(source);
  }
  for (const char* kind : {"machine", "material", "nozzle", "profile"}) {
    if (!st.seen.count(kind)) {
      return Status::DataError(std::string(source) + ": the file has no " + kind + " line");
    }
  }
  return Assemble(std::move(p), source);
}

std::string FormatExchangeCsv(const ExchangeDocument& doc) {
  std::string out =
      "# fdm calibration export. Lengths mm, temperatures C, speeds mm/s, flows mm3/s.\n"
      "# machine,name,model,envelope_x_mm,envelope_y_mm,envelope_z_mm,max_liquefier_c,"
      "max_chamber_c\n"
      "# material,name,description\n"
      "# nozzle,name,tip_diameter_mm,min_layer_mm,max_layer_mm,min_road_width_mm,"
      "max_road_width_mm\n"
      "# profile,name,machine,material,nozzle,liquefier_c,chamber_c,head_speed_mm_per_s,"
      "build_style\n"
      "# run,uid,created_at,operator,liquefier_c,chamber_c,build_style,flow_setting,notes\n"
      "# measurement,run_uid,layer_thickness_mm,flow_mm3_per_s,road_width_mm,position,z_mm,"
      "quality,measured_at,operator\n"
      "# fit,uid,model,origin,created_at,operator,notes,rms_residual_mm,points,active,run_uids\n"
      "# curve,fit_uid,layer_thickness_mm,min_width_mm,max_width_mm,k0,k1_per_mm,c0_mm,c1,"
      "rms_residual_mm,max_residual_mm,points\n"
      "# knot,fit_uid,layer_thickness_mm,flow_mm3_per_s,road_width_mm\n"
      "# withdrawal,run_uid,measurement (its place in the run, from 1),withdrawn_at,operator,"
      "reason\n";
  CsvLine(out,
          {"format", std::string(kExchangeFormatName), std::to_string(kExchangeFormatVersion)});
  const Machine& m = doc.machine;
  CsvLine(out, {"machine", m.name, m.model, CsvNum(m.envelope_x.mm()), CsvNum(m.envelope_y.mm()),
                CsvNum(m.envelope_z.mm()), CsvNum(m.max_liquefier_c), CsvNum(m.max_chamber_c)});
  CsvLine(out, {"material", doc.material.name, doc.material.description});
  const Nozzle& n = doc.nozzle;
  CsvLine(out,
          {"nozzle", n.name, CsvNum(n.tip_diameter.mm()), CsvNum(n.min_layer.mm()),
           CsvNum(n.max_layer.mm()), CsvNum(n.min_road_width.mm()), CsvNum(n.max_road_width.mm())});
  const ProfileSpec& p = doc.profile;
  CsvLine(out, {"profile", p.name, p.machine, p.material, p.nozzle, CsvNum(p.liquefier_c),
                CsvNum(p.chamber_c), CsvNum(p.head_speed_mm_per_s),
                std::string(BuildStyleName(p.style))});
  for (const ExchangeRun& er : doc.runs) {
    const CalibrationRun& r = er.run;
    CsvLine(out, {"run", r.uid, r.created_at, r.operator_name, CsvNum(r.parameters.liquefier_c),
                  CsvNum(r.parameters.chamber_c), std::string(BuildStyleName(r.parameters.style)),
                  std::string(FlowSettingName(r.parameters.flow)), r.notes});
    for (size_t i = 0; i < er.measurements.size(); ++i) {
      const Measurement& x = er.measurements[i];
      CsvLine(out, {"measurement", r.uid, CsvNum(x.thickness.mm()), CsvNum(x.flow_mm3_per_s),
                    CsvNum(x.width.mm()), x.position, x.z ? CsvNum(x.z->mm()) : std::string(),
                    x.quality, x.measured_at, x.operator_name});
      if (x.withdrawal) {
        CsvLine(out, {"withdrawal", r.uid, std::to_string(i + 1), x.withdrawal->at,
                      x.withdrawal->operator_name, x.withdrawal->reason});
      }
    }
  }
  for (const FitRecord& f : doc.fits) {
    std::string uids;
    for (const std::string& u : f.run_uids) uids += (uids.empty() ? "" : " ") + u;
    CsvLine(out, {"fit", f.uid, std::string(FlowModelKindName(f.model)),
                  std::string(FitOriginName(f.origin)), f.created_at, f.operator_name, f.notes,
                  CsvOpt(f.rms_mm), std::to_string(f.points), f.active ? "yes" : "no", uids});
    for (const StoredCurve& sc : f.curves) {
      const FlowCurve& c = sc.curve;
      const bool cont = c.kind() == FlowModelKind::kContinuous;
      const ContinuousCoefficients& k = c.coefficients();
      CsvLine(out, {"curve", f.uid, CsvNum(c.thickness().mm()), CsvNum(c.min_width().mm()),
                    CsvNum(c.max_width().mm()), cont ? CsvNum(k.k0) : "",
                    cont ? CsvNum(k.k1_per_mm) : "", cont ? CsvNum(k.c0_mm) : "",
                    cont ? CsvNum(k.c1) : "", sc.residual ? CsvNum(sc.residual->rms_mm) : "",
                    sc.residual ? CsvNum(sc.residual->max_abs_mm) : "",
                    std::to_string(sc.residual ? sc.residual->points : 0)});
      for (const FlowKnot& kn : c.knots()) {
        CsvLine(out, {"knot", f.uid, CsvNum(c.thickness().mm()), CsvNum(kn.flow_mm3_per_s),
                      CsvNum(kn.width_mm)});
      }
    }
  }
  return out;
}

}  // namespace fdm::calibdb
