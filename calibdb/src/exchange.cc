#include "fdm/calibdb/exchange.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>

#include "fdm/common/json_writer.h"
#include "json_reader.h"
#include "validate.h"

namespace fdm::calibdb {
namespace {

constexpr std::string_view kFormatName = "fdm-calib";
constexpr int kFormatVersion = 1;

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

struct Parsed {
  ExchangeDocument doc;
  std::vector<std::string> run_where;  // per run, where it was read
  std::vector<std::vector<std::string>> measurement_where;
  std::vector<RawFit> fits;
};

Status Bad(std::string_view source, std::string_view where, const Status& s) {
  return Status::DataError(std::string(source) + ": " + std::string(where) + ": " + s.message());
}

Status CheckRunValues(const CalibrationRun& r, const Machine& machine) {
  FDM_RETURN_IF_ERROR(CheckUid("run uid", r.uid));
  FDM_RETURN_IF_ERROR(CheckTimestamp("created at", r.created_at));
  if (r.operator_name.empty()) return Status::InvalidArgument("the run has no operator");
  FDM_RETURN_IF_ERROR(CheckText("operator", r.operator_name, 100));
  FDM_RETURN_IF_ERROR(CheckText("notes", r.notes));
  ProfileSpec probe;
  probe.name = "run";
  probe.liquefier_c = r.parameters.liquefier_c;
  probe.chamber_c = r.parameters.chamber_c;
  probe.head_speed_mm_per_s = 1.0;
  return CheckProfile(probe, machine);
}

Result<FlowCurve> BuildCurve(const RawCurve& c, FlowModelKind model, double v) {
  if (model == FlowModelKind::kContinuous) {
    if (!c.coefficients || !c.knots.empty()) {
      return Status::InvalidArgument(
          "a continuous curve needs k0, k1_per_mm, c0_mm and c1 "
          "and no knots");
    }
    return FlowCurve::Continuous(Length::Mm(c.h_mm), v, *c.coefficients, Length::Mm(c.min_w),
                                 Length::Mm(c.max_w));
  }
  if (c.coefficients) {
    return Status::InvalidArgument("a piecewise_log curve has knots, not coefficients");
  }
  return FlowCurve::PiecewiseLog(Length::Mm(c.h_mm), v, c.knots, Length::Mm(c.min_w),
                                 Length::Mm(c.max_w));
}

Status CheckResidual(const RawCurve& c) {
  for (const std::optional<double>& x : {c.rms, c.max_abs}) {
    if (x && (!std::isfinite(*x) || *x < 0)) {
      return Status::InvalidArgument("residuals must be finite and not negative");
    }
  }
  if (c.points < 0 || c.points > 1'000'000'000) {
    return Status::InvalidArgument("a point count must be 0 to 1000000000");
  }
  return Status::Ok();
}

// Checks everything and builds the curves: a document that passes can be stored as it is.
Result<ExchangeDocument> Assemble(Parsed p, std::string_view source) {
  ExchangeDocument& doc = p.doc;
  if (Status s = CheckMachine(doc.machine); !s.ok()) return Bad(source, "machine", s);
  if (Status s = CheckMaterial(doc.material); !s.ok()) return Bad(source, "material", s);
  if (Status s = CheckNozzle(doc.nozzle); !s.ok()) return Bad(source, "nozzle", s);
  if (Status s = CheckProfile(doc.profile, doc.machine); !s.ok()) return Bad(source, "profile", s);
  if (doc.profile.machine != doc.machine.name || doc.profile.material != doc.material.name ||
      doc.profile.nozzle != doc.nozzle.name) {
    return Status::DataError(std::string(source) +
                             ": profile: it names a machine, material or nozzle other than the "
                             "ones the file describes");
  }
  std::set<std::string> run_uids;
  for (size_t i = 0; i < doc.runs.size(); ++i) {
    CalibrationRun& run = doc.runs[i].run;
    run.profile = doc.profile.name;
    if (Status s = CheckRunValues(run, doc.machine); !s.ok()) {
      return Bad(source, p.run_where[i], s);
    }
    if (!run_uids.insert(run.uid).second) {
      return Bad(source, p.run_where[i], Status::InvalidArgument("run " + run.uid + " twice"));
    }
    for (size_t k = 0; k < doc.runs[i].measurements.size(); ++k) {
      Measurement& m = doc.runs[i].measurements[k];
      Status s = CheckMeasurement(m, doc.nozzle);
      if (s.ok() && (m.measured_at.empty() || m.operator_name.empty())) {
        s = Status::InvalidArgument("a measurement needs its time and operator");
      }
      if (!s.ok()) return Bad(source, p.measurement_where[i][k], s);
    }
    doc.runs[i].run.measurements = static_cast<int64_t>(doc.runs[i].measurements.size());
  }
  std::set<std::string> fit_uids;
  for (RawFit& rf : p.fits) {
    FitRecord& fit = rf.fit;
    fit.profile = doc.profile.name;
    Status s = CheckUid("fit uid", fit.uid);
    if (s.ok()) s = CheckTimestamp("created at", fit.created_at);
    if (s.ok() && fit.operator_name.empty()) s = Status::InvalidArgument("the fit has no operator");
    if (s.ok()) s = CheckText("operator", fit.operator_name, 100);
    if (s.ok()) s = CheckText("notes", fit.notes);
    if (s.ok() && fit.rms_mm && (!std::isfinite(*fit.rms_mm) || *fit.rms_mm < 0)) {
      s = Status::InvalidArgument("rms_residual_mm must be finite and not negative");
    }
    if (s.ok() && (fit.points < 0 || fit.points > 1'000'000'000)) {
      s = Status::InvalidArgument("points must be 0 to 1000000000");
    }
    for (const std::string& u : fit.run_uids) {
      if (s.ok()) s = CheckUid("run uid", u);
    }
    if (s.ok() && rf.curves.empty()) s = Status::InvalidArgument("the fit has no curves");
    if (s.ok() && !fit_uids.insert(fit.uid).second) {
      s = Status::InvalidArgument("fit " + fit.uid + " twice");
    }
    if (!s.ok()) return Bad(source, rf.where, s);
    std::sort(rf.curves.begin(), rf.curves.end(),
              [](const RawCurve& a, const RawCurve& b) { return a.h_mm < b.h_mm; });
    for (size_t i = 0; i < rf.curves.size(); ++i) {
      const RawCurve& c = rf.curves[i];
      Status cs = CheckResidual(c);
      if (cs.ok() && i > 0 && c.h_mm - rf.curves[i - 1].h_mm <= kSameThicknessMm) {
        cs = Status::InvalidArgument("two curves for one layer thickness");
      }
      if (cs.ok() && !(c.h_mm >= doc.nozzle.min_layer.mm() - kSameThicknessMm &&
                       c.h_mm <= doc.nozzle.max_layer.mm() + kSameThicknessMm)) {
        cs = Status::InvalidArgument("layer thickness " + DescribeLength(Length::Mm(c.h_mm)) +
                                     " is outside the nozzle's range");
      }
      if (!cs.ok()) return Bad(source, c.where, cs);
      Result<FlowCurve> curve = BuildCurve(c, fit.model, doc.profile.head_speed_mm_per_s);
      if (!curve) return Bad(source, c.where, curve.error());
      std::optional<CurveResidual> residual;
      if (c.rms) {
        residual = CurveResidual{Length::Mm(c.h_mm), static_cast<int>(c.points), *c.rms,
                                 c.max_abs.value_or(*c.rms)};
      }
      fit.curves.push_back({std::move(*curve), residual});
    }
    doc.fits.push_back(std::move(fit));
  }
  return std::move(doc);
}

// ---- JSON ---------------------------------------------------------------------------------

// Reads the members of one JSON object, refusing unknown ones and wrong types.
class ObjectReader {
 public:
  ObjectReader(const JsonValue& v, std::string path) : v_(v), path_(std::move(path)) {}

  Status Check(std::initializer_list<std::string_view> allowed) const {
    if (v_.type != JsonValue::Type::kObject) return Fail("", "expected an object");
    for (const std::string& k : v_.keys) {
      bool known = false;
      for (std::string_view a : allowed) known = known || a == k;
      if (!known) return Fail("", "unknown member '" + k.substr(0, 60) + "'");
    }
    return Status::Ok();
  }

  Status Str(std::string_view key, std::string& out, bool required = true) const {
    const JsonValue* m = v_.Find(key);
    if (!m) return required ? Fail(key, "missing") : Status::Ok();
    if (m->type != JsonValue::Type::kString) return WrongType(key, "a string", *m);
    out = m->string;
    return Status::Ok();
  }

  Status Num(std::string_view key, double& out) const {
    const JsonValue* m = v_.Find(key);
    if (!m) return Fail(key, "missing");
    if (m->type != JsonValue::Type::kNumber) return WrongType(key, "a number", *m);
    out = m->number;
    return Status::Ok();
  }

  Status OptNum(std::string_view key, std::optional<double>& out) const {
    const JsonValue* m = v_.Find(key);
    if (!m || m->type == JsonValue::Type::kNull) return Status::Ok();
    if (m->type != JsonValue::Type::kNumber) return WrongType(key, "a number or null", *m);
    out = m->number;
    return Status::Ok();
  }

  Status Int(std::string_view key, int64_t& out, bool required = true) const {
    const JsonValue* m = v_.Find(key);
    if (!m) return required ? Fail(key, "missing") : Status::Ok();
    if (m->type != JsonValue::Type::kNumber || m->number != std::floor(m->number) ||
        std::fabs(m->number) > 1e15) {
      return WrongType(key, "a whole number", *m);
    }
    out = static_cast<int64_t>(m->number);
    return Status::Ok();
  }

  Status Bool(std::string_view key, bool& out) const {
    const JsonValue* m = v_.Find(key);
    if (!m) return Status::Ok();
    if (m->type != JsonValue::Type::kBool) return WrongType(key, "true or false", *m);
    out = m->boolean;
    return Status::Ok();
  }

  Result<const JsonValue*> Member(std::string_view key, JsonValue::Type type,
                                  bool required = true) const {
    const JsonValue* m = v_.Find(key);
    if (!m) {
      if (required) return Fail(key, "missing");
      return static_cast<const JsonValue*>(nullptr);
    }
    if (m->type != type) return WrongType(key, std::string(JsonTypeName(type)), *m);
    return m;
  }

  std::string Path(std::string_view key) const {
    return key.empty() ? path_ : path_ + "." + std::string(key);
  }

 private:
  Status Fail(std::string_view key, const std::string& what) const {
    return Status::DataError(Path(key) + ": " + what);
  }
  Status WrongType(std::string_view key, const std::string& want, const JsonValue& got) const {
    return Fail(key, "expected " + want + ", found " + std::string(JsonTypeName(got.type)));
  }

  const JsonValue& v_;
  std::string path_;
};

Status LengthMember(const ObjectReader& r, std::string_view key, Length& out) {
  double mm = 0;
  FDM_RETURN_IF_ERROR(r.Num(key, mm));
  out = Length::Mm(mm);
  return Status::Ok();
}

Status EnumMember(const ObjectReader& r, std::string_view key, BuildStyle& out) {
  std::string text;
  FDM_RETURN_IF_ERROR(r.Str(key, text));
  Result<BuildStyle> v = ParseBuildStyle(text);
  if (!v) return Status::DataError(r.Path(key) + ": " + v.error().message());
  out = *v;
  return Status::Ok();
}

Status ReadMachine(const JsonValue& v, Machine& m) {
  ObjectReader r(v, "machine");
  FDM_RETURN_IF_ERROR(r.Check({"name", "model", "envelope_x_mm", "envelope_y_mm", "envelope_z_mm",
                               "max_liquefier_c", "max_chamber_c"}));
  FDM_RETURN_IF_ERROR(r.Str("name", m.name));
  FDM_RETURN_IF_ERROR(r.Str("model", m.model));
  FDM_RETURN_IF_ERROR(LengthMember(r, "envelope_x_mm", m.envelope_x));
  FDM_RETURN_IF_ERROR(LengthMember(r, "envelope_y_mm", m.envelope_y));
  FDM_RETURN_IF_ERROR(LengthMember(r, "envelope_z_mm", m.envelope_z));
  FDM_RETURN_IF_ERROR(r.Num("max_liquefier_c", m.max_liquefier_c));
  return r.Num("max_chamber_c", m.max_chamber_c);
}

Status ReadMaterial(const JsonValue& v, Material& m) {
  ObjectReader r(v, "material");
  FDM_RETURN_IF_ERROR(r.Check({"name", "description"}));
  FDM_RETURN_IF_ERROR(r.Str("name", m.name));
  return r.Str("description", m.description, false);
}

Status ReadNozzle(const JsonValue& v, Nozzle& n) {
  ObjectReader r(v, "nozzle");
  FDM_RETURN_IF_ERROR(r.Check({"name", "tip_diameter_mm", "min_layer_mm", "max_layer_mm",
                               "min_road_width_mm", "max_road_width_mm"}));
  FDM_RETURN_IF_ERROR(r.Str("name", n.name));
  FDM_RETURN_IF_ERROR(LengthMember(r, "tip_diameter_mm", n.tip_diameter));
  FDM_RETURN_IF_ERROR(LengthMember(r, "min_layer_mm", n.min_layer));
  FDM_RETURN_IF_ERROR(LengthMember(r, "max_layer_mm", n.max_layer));
  FDM_RETURN_IF_ERROR(LengthMember(r, "min_road_width_mm", n.min_road_width));
  return LengthMember(r, "max_road_width_mm", n.max_road_width);
}

Status ReadProfile(const JsonValue& v, ProfileSpec& p) {
  ObjectReader r(v, "profile");
  FDM_RETURN_IF_ERROR(r.Check({"name", "machine", "material", "nozzle", "liquefier_c", "chamber_c",
                               "head_speed_mm_per_s", "build_style"}));
  FDM_RETURN_IF_ERROR(r.Str("name", p.name));
  FDM_RETURN_IF_ERROR(r.Str("machine", p.machine));
  FDM_RETURN_IF_ERROR(r.Str("material", p.material));
  FDM_RETURN_IF_ERROR(r.Str("nozzle", p.nozzle));
  FDM_RETURN_IF_ERROR(r.Num("liquefier_c", p.liquefier_c));
  FDM_RETURN_IF_ERROR(r.Num("chamber_c", p.chamber_c));
  FDM_RETURN_IF_ERROR(r.Num("head_speed_mm_per_s", p.head_speed_mm_per_s));
  return EnumMember(r, "build_style", p.style);
}

Status ReadMeasurement(const JsonValue& v, const std::string& path, Measurement& m) {
  ObjectReader r(v, path);
  FDM_RETURN_IF_ERROR(r.Check({"layer_thickness_mm", "flow_mm3_per_s", "road_width_mm", "position",
                               "z_mm", "quality", "measured_at", "operator"}));
  FDM_RETURN_IF_ERROR(LengthMember(r, "layer_thickness_mm", m.thickness));
  FDM_RETURN_IF_ERROR(r.Num("flow_mm3_per_s", m.flow_mm3_per_s));
  FDM_RETURN_IF_ERROR(LengthMember(r, "road_width_mm", m.width));
  FDM_RETURN_IF_ERROR(r.Str("position", m.position, false));
  std::optional<double> z;
  FDM_RETURN_IF_ERROR(r.OptNum("z_mm", z));
  if (z) m.z = Length::Mm(*z);
  FDM_RETURN_IF_ERROR(r.Str("quality", m.quality, false));
  FDM_RETURN_IF_ERROR(r.Str("measured_at", m.measured_at));
  return r.Str("operator", m.operator_name);
}

Status ReadRun(const JsonValue& v, const std::string& path, Parsed& p) {
  ObjectReader r(v, path);
  FDM_RETURN_IF_ERROR(r.Check({"uid", "created_at", "operator", "liquefier_c", "chamber_c",
                               "build_style", "flow_setting", "notes", "measurements"}));
  ExchangeRun er;
  CalibrationRun& run = er.run;
  FDM_RETURN_IF_ERROR(r.Str("uid", run.uid));
  FDM_RETURN_IF_ERROR(r.Str("created_at", run.created_at));
  FDM_RETURN_IF_ERROR(r.Str("operator", run.operator_name));
  FDM_RETURN_IF_ERROR(r.Num("liquefier_c", run.parameters.liquefier_c));
  FDM_RETURN_IF_ERROR(r.Num("chamber_c", run.parameters.chamber_c));
  FDM_RETURN_IF_ERROR(EnumMember(r, "build_style", run.parameters.style));
  std::string flow;
  FDM_RETURN_IF_ERROR(r.Str("flow_setting", flow));
  Result<FlowSetting> f = ParseFlowSetting(flow);
  if (!f) return Status::DataError(r.Path("flow_setting") + ": " + f.error().message());
  run.parameters.flow = *f;
  FDM_RETURN_IF_ERROR(r.Str("notes", run.notes, false));
  Result<const JsonValue*> ms = r.Member("measurements", JsonValue::Type::kArray, false);
  if (!ms) return ms.error();
  std::vector<std::string> where;
  if (*ms) {
    for (size_t i = 0; i < (*ms)->array.size(); ++i) {
      const std::string mp = path + ".measurements[" + std::to_string(i) + "]";
      Measurement m;
      FDM_RETURN_IF_ERROR(ReadMeasurement((*ms)->array[i], mp, m));
      er.measurements.push_back(std::move(m));
      where.push_back(mp);
    }
  }
  p.doc.runs.push_back(std::move(er));
  p.run_where.push_back(path);
  p.measurement_where.push_back(std::move(where));
  return Status::Ok();
}

Status ReadCurve(const JsonValue& v, const std::string& path, RawCurve& c) {
  ObjectReader r(v, path);
  FDM_RETURN_IF_ERROR(
      r.Check({"layer_thickness_mm", "min_width_mm", "max_width_mm", "k0", "k1_per_mm", "c0_mm",
               "c1", "knots", "rms_residual_mm", "max_residual_mm", "points"}));
  c.where = path;
  FDM_RETURN_IF_ERROR(r.Num("layer_thickness_mm", c.h_mm));
  FDM_RETURN_IF_ERROR(r.Num("min_width_mm", c.min_w));
  FDM_RETURN_IF_ERROR(r.Num("max_width_mm", c.max_w));
  std::optional<double> k0, k1, c0, c1;
  FDM_RETURN_IF_ERROR(r.OptNum("k0", k0));
  FDM_RETURN_IF_ERROR(r.OptNum("k1_per_mm", k1));
  FDM_RETURN_IF_ERROR(r.OptNum("c0_mm", c0));
  FDM_RETURN_IF_ERROR(r.OptNum("c1", c1));
  if (k0 || k1 || c0 || c1) {
    if (!(k0 && k1 && c0 && c1)) {
      return Status::DataError(path +
                               ": a continuous curve needs all of k0, k1_per_mm, c0_mm "
                               "and c1");
    }
    c.coefficients = ContinuousCoefficients{*k0, *k1, *c0, *c1};
  }
  Result<const JsonValue*> knots = r.Member("knots", JsonValue::Type::kArray, false);
  if (!knots) return knots.error();
  if (*knots) {
    for (size_t i = 0; i < (*knots)->array.size(); ++i) {
      ObjectReader kr((*knots)->array[i], path + ".knots[" + std::to_string(i) + "]");
      FDM_RETURN_IF_ERROR(kr.Check({"flow_mm3_per_s", "road_width_mm"}));
      FlowKnot k;
      FDM_RETURN_IF_ERROR(kr.Num("flow_mm3_per_s", k.flow_mm3_per_s));
      FDM_RETURN_IF_ERROR(kr.Num("road_width_mm", k.width_mm));
      c.knots.push_back(k);
    }
  }
  FDM_RETURN_IF_ERROR(r.OptNum("rms_residual_mm", c.rms));
  FDM_RETURN_IF_ERROR(r.OptNum("max_residual_mm", c.max_abs));
  return r.Int("points", c.points, false);
}

Status ReadFit(const JsonValue& v, const std::string& path, Parsed& p) {
  ObjectReader r(v, path);
  FDM_RETURN_IF_ERROR(r.Check({"uid", "model", "origin", "created_at", "operator", "notes",
                               "rms_residual_mm", "points", "active", "run_uids", "curves"}));
  RawFit rf;
  rf.where = path;
  FitRecord& fit = rf.fit;
  FDM_RETURN_IF_ERROR(r.Str("uid", fit.uid));
  std::string text;
  FDM_RETURN_IF_ERROR(r.Str("model", text));
  Result<FlowModelKind> model = ParseFlowModelKind(text);
  if (!model) return Status::DataError(r.Path("model") + ": " + model.error().message());
  fit.model = *model;
  text = "import";
  FDM_RETURN_IF_ERROR(r.Str("origin", text, false));
  Result<FitOrigin> origin = ParseFitOrigin(text);
  if (!origin) return Status::DataError(r.Path("origin") + ": " + origin.error().message());
  fit.origin = *origin;
  FDM_RETURN_IF_ERROR(r.Str("created_at", fit.created_at));
  FDM_RETURN_IF_ERROR(r.Str("operator", fit.operator_name));
  FDM_RETURN_IF_ERROR(r.Str("notes", fit.notes, false));
  FDM_RETURN_IF_ERROR(r.OptNum("rms_residual_mm", fit.rms_mm));
  FDM_RETURN_IF_ERROR(r.Int("points", fit.points, false));
  FDM_RETURN_IF_ERROR(r.Bool("active", fit.active));
  Result<const JsonValue*> runs = r.Member("run_uids", JsonValue::Type::kArray, false);
  if (!runs) return runs.error();
  if (*runs) {
    for (size_t i = 0; i < (*runs)->array.size(); ++i) {
      const JsonValue& u = (*runs)->array[i];
      if (u.type != JsonValue::Type::kString) {
        return Status::DataError(path + ".run_uids[" + std::to_string(i) + "]: expected a string");
      }
      fit.run_uids.push_back(u.string);
    }
  }
  Result<const JsonValue*> curves = r.Member("curves", JsonValue::Type::kArray);
  if (!curves) return curves.error();
  for (size_t i = 0; i < (*curves)->array.size(); ++i) {
    RawCurve c;
    FDM_RETURN_IF_ERROR(
        ReadCurve((*curves)->array[i], path + ".curves[" + std::to_string(i) + "]", c));
    rf.curves.push_back(std::move(c));
  }
  p.fits.push_back(std::move(rf));
  return Status::Ok();
}

Status ReadDocument(const JsonValue& root, Parsed& p) {
  ObjectReader r(root, "document");
  FDM_RETURN_IF_ERROR(
      r.Check({"format", "version", "machine", "material", "nozzle", "profile", "runs", "fits"}));
  std::string format;
  FDM_RETURN_IF_ERROR(r.Str("format", format));
  int64_t version = 0;
  FDM_RETURN_IF_ERROR(r.Int("version", version));
  if (format != kFormatName) {
    return Status::DataError("document.format: '" + format.substr(0, 40) + "' is not '" +
                             std::string(kFormatName) + "'");
  }
  if (version != kFormatVersion) {
    return Status::DataError("document.version: version " + std::to_string(version) +
                             " is not supported (this program reads version 1)");
  }
  for (auto [key, reader] : {std::pair<std::string_view, int>{"machine", 0},
                             {"material", 1},
                             {"nozzle", 2},
                             {"profile", 3}}) {
    Result<const JsonValue*> m = r.Member(key, JsonValue::Type::kObject);
    if (!m) return m.error();
    Status s = reader == 0   ? ReadMachine(**m, p.doc.machine)
               : reader == 1 ? ReadMaterial(**m, p.doc.material)
               : reader == 2 ? ReadNozzle(**m, p.doc.nozzle)
                             : ReadProfile(**m, p.doc.profile);
    FDM_RETURN_IF_ERROR(s);
  }
  Result<const JsonValue*> runs = r.Member("runs", JsonValue::Type::kArray, false);
  if (!runs) return runs.error();
  if (*runs) {
    for (size_t i = 0; i < (*runs)->array.size(); ++i) {
      FDM_RETURN_IF_ERROR(ReadRun((*runs)->array[i], "runs[" + std::to_string(i) + "]", p));
    }
  }
  Result<const JsonValue*> fits = r.Member("fits", JsonValue::Type::kArray, false);
  if (!fits) return fits.error();
  if (*fits) {
    for (size_t i = 0; i < (*fits)->array.size(); ++i) {
      FDM_RETURN_IF_ERROR(ReadFit((*fits)->array[i], "fits[" + std::to_string(i) + "]", p));
    }
  }
  return Status::Ok();
}

// ---- CSV ----------------------------------------------------------------------------------

struct CsvRecord {
  int line = 0;
  std::vector<std::string> fields;
};

constexpr size_t kMaxCsvFields = 64;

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
  Parsed& p;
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
  Parsed& p = st.p;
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
  Parsed& p = st.p;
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

// A 'fit' line.
Status ReadFitLine(const CsvReader& r, CsvState& st) {
  Parsed& p = st.p;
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
  Parsed& p = st.p;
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
  Parsed& p = st.p;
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
      {"knot", ReadKnotLine},
  };
  auto it = kReaders.find(kind);
  if (it == kReaders.end()) {
    return r.Fail("unknown record kind '" + kind.substr(0, 40) +
                  "' (format, machine, material, nozzle, profile, run, measurement, fit, curve, "
                  "knot)");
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

std::string CsvNum(double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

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

Result<ExchangeFormat> ParseExchangeFormat(std::string_view text) {
  if (text == "json") return ExchangeFormat::kJson;
  if (text == "csv") return ExchangeFormat::kCsv;
  return Status::InvalidArgument("unknown format '" + std::string(text) + "' (use json or csv)");
}

Result<ExchangeDocument> ParseExchange(std::string_view text, std::string_view source) {
  size_t i = 0;
  while (i < text.size() &&
         (text[i] == ' ' || text[i] == '\t' || text[i] == '\n' || text[i] == '\r')) {
    ++i;
  }
  if (i < text.size() && text[i] == '{') return ParseExchangeJson(text, source);
  return ParseExchangeCsv(text, source);
}

Result<ExchangeDocument> ParseExchangeJson(std::string_view text, std::string_view source) {
  Result<JsonValue> root = ParseJson(text);
  if (!root) return root.error().WithContext(source);
  Parsed p;
  Status s = ReadDocument(*root, p);
  if (!s.ok()) return s.WithContext(source);
  return Assemble(std::move(p), source);
}

Result<ExchangeDocument> ParseExchangeCsv(std::string_view text, std::string_view source) {
  if (text.empty()) return Status::DataError(std::string(source) + ": the file is empty");
  Result<std::vector<CsvRecord>> records = TokenizeCsv(text);
  if (!records) return records.error().WithContext(source);
  if (records->empty()) return Status::DataError(std::string(source) + ": no records");
  const CsvRecord& first = records->front();
  if (first.fields.size() != 3 || first.fields[0] != "format" || first.fields[1] != kFormatName ||
      first.fields[2] != std::to_string(kFormatVersion)) {
    return Status::DataError(std::string(source) + ": line " + std::to_string(first.line) +
                             ": the first record must be 'format,fdm-calib,1'");
  }
  Parsed p;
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
      "# knot,fit_uid,layer_thickness_mm,flow_mm3_per_s,road_width_mm\n";
  CsvLine(out, {"format", std::string(kFormatName), std::to_string(kFormatVersion)});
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
    for (const Measurement& x : er.measurements) {
      CsvLine(out, {"measurement", r.uid, CsvNum(x.thickness.mm()), CsvNum(x.flow_mm3_per_s),
                    CsvNum(x.width.mm()), x.position, x.z ? CsvNum(x.z->mm()) : std::string(),
                    x.quality, x.measured_at, x.operator_name});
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

std::string FormatExchangeJson(const ExchangeDocument& doc) {
  JsonWriter w;
  w.BeginObject().Member("format", kFormatName).Member("version", kFormatVersion);
  const Machine& m = doc.machine;
  w.Key("machine").BeginObject().Member("name", m.name).Member("model", m.model);
  w.Member("envelope_x_mm", m.envelope_x.mm()).Member("envelope_y_mm", m.envelope_y.mm());
  w.Member("envelope_z_mm", m.envelope_z.mm()).Member("max_liquefier_c", m.max_liquefier_c);
  w.Member("max_chamber_c", m.max_chamber_c).EndObject();
  w.Key("material").BeginObject().Member("name", doc.material.name);
  w.Member("description", doc.material.description).EndObject();
  const Nozzle& n = doc.nozzle;
  w.Key("nozzle").BeginObject().Member("name", n.name);
  w.Member("tip_diameter_mm", n.tip_diameter.mm()).Member("min_layer_mm", n.min_layer.mm());
  w.Member("max_layer_mm", n.max_layer.mm()).Member("min_road_width_mm", n.min_road_width.mm());
  w.Member("max_road_width_mm", n.max_road_width.mm()).EndObject();
  const ProfileSpec& p = doc.profile;
  w.Key("profile").BeginObject().Member("name", p.name).Member("machine", p.machine);
  w.Member("material", p.material).Member("nozzle", p.nozzle);
  w.Member("liquefier_c", p.liquefier_c).Member("chamber_c", p.chamber_c);
  w.Member("head_speed_mm_per_s", p.head_speed_mm_per_s);
  w.Member("build_style", BuildStyleName(p.style)).EndObject();
  w.Key("runs").BeginArray();
  for (const ExchangeRun& er : doc.runs) {
    const CalibrationRun& r = er.run;
    w.BeginObject().Member("uid", r.uid).Member("created_at", r.created_at);
    w.Member("operator", r.operator_name).Member("liquefier_c", r.parameters.liquefier_c);
    w.Member("chamber_c", r.parameters.chamber_c);
    w.Member("build_style", BuildStyleName(r.parameters.style));
    w.Member("flow_setting", FlowSettingName(r.parameters.flow)).Member("notes", r.notes);
    w.Key("measurements").BeginArray();
    for (const Measurement& x : er.measurements) {
      w.BeginObject().Member("layer_thickness_mm", x.thickness.mm());
      w.Member("flow_mm3_per_s", x.flow_mm3_per_s).Member("road_width_mm", x.width.mm());
      w.Member("position", x.position).Key("z_mm");
      if (x.z) {
        w.Number(x.z->mm());
      } else {
        w.Null();
      }
      w.Member("quality", x.quality).Member("measured_at", x.measured_at);
      w.Member("operator", x.operator_name).EndObject();
    }
    w.EndArray().EndObject();
  }
  w.EndArray().Key("fits").BeginArray();
  for (const FitRecord& f : doc.fits) {
    w.BeginObject().Member("uid", f.uid).Member("model", FlowModelKindName(f.model));
    w.Member("origin", FitOriginName(f.origin)).Member("created_at", f.created_at);
    w.Member("operator", f.operator_name).Member("notes", f.notes).Key("rms_residual_mm");
    if (f.rms_mm) {
      w.Number(*f.rms_mm);
    } else {
      w.Null();
    }
    w.Member("points", f.points).Member("active", f.active).Key("run_uids").BeginArray();
    for (const std::string& u : f.run_uids) w.String(u);
    w.EndArray().Key("curves").BeginArray();
    for (const StoredCurve& sc : f.curves) {
      const FlowCurve& c = sc.curve;
      w.BeginObject().Member("layer_thickness_mm", c.thickness().mm());
      w.Member("min_width_mm", c.min_width().mm()).Member("max_width_mm", c.max_width().mm());
      if (c.kind() == FlowModelKind::kContinuous) {
        const ContinuousCoefficients& k = c.coefficients();
        w.Member("k0", k.k0).Member("k1_per_mm", k.k1_per_mm).Member("c0_mm", k.c0_mm);
        w.Member("c1", k.c1);
      } else {
        w.Key("knots").BeginArray();
        for (const FlowKnot& kn : c.knots()) {
          w.BeginObject().Member("flow_mm3_per_s", kn.flow_mm3_per_s);
          w.Member("road_width_mm", kn.width_mm).EndObject();
        }
        w.EndArray();
      }
      if (sc.residual) {
        w.Member("rms_residual_mm", sc.residual->rms_mm);
        w.Member("max_residual_mm", sc.residual->max_abs_mm);
        w.Member("points", sc.residual->points);
      }
      w.EndObject();
    }
    w.EndArray().EndObject();
  }
  w.EndArray().EndObject();
  return w.str() + "\n";
}

}  // namespace fdm::calibdb
