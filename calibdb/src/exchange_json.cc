// The JSON encoding of export documents: read with nlohmann-json (strictly: RFC 8259, no
// duplicate keys, nesting at most kMaxJsonDepth deep, unknown members refused), written with
// fdm::JsonWriter.
#include <algorithm>
#include <cmath>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "exchange_parsed.h"
#include "fdm/common/json_writer.h"
#include "fdm/common/utf8.h"

namespace fdm::calibdb {
namespace {

// A document is 6 levels deep; anything far deeper is not one, and is not built in memory.
constexpr int kMaxJsonDepth = 64;

using Json = nlohmann::json;

// Reads the members of one JSON object, refusing unknown ones and wrong types.
class ObjectReader {
 public:
  ObjectReader(const Json& v, std::string path) : v_(v), path_(std::move(path)) {}

  Status Check(std::initializer_list<std::string_view> allowed) const {
    if (!v_.is_object()) return Fail("", "expected an object");
    for (const auto& [k, value] : v_.items()) {
      bool known = false;
      for (std::string_view a : allowed) known = known || a == k;
      if (!known) return Fail("", "unknown member '" + k.substr(0, 60) + "'");
    }
    return Status::Ok();
  }

  Status Str(std::string_view key, std::string& out, bool required = true) const {
    const Json* m = Find(key);
    if (!m) return required ? Fail(key, "missing") : Status::Ok();
    if (!m->is_string()) return WrongType(key, "a string", *m);
    out = m->get_ref<const std::string&>();
    return Status::Ok();
  }

  Status Num(std::string_view key, double& out) const {
    const Json* m = Find(key);
    if (!m) return Fail(key, "missing");
    if (!m->is_number()) return WrongType(key, "a number", *m);
    out = m->get<double>();
    return Status::Ok();
  }

  Status OptNum(std::string_view key, std::optional<double>& out) const {
    const Json* m = Find(key);
    if (!m || m->is_null()) return Status::Ok();
    if (!m->is_number()) return WrongType(key, "a number or null", *m);
    out = m->get<double>();
    return Status::Ok();
  }

  Status Int(std::string_view key, int64_t& out, bool required = true) const {
    const Json* m = Find(key);
    if (!m) return required ? Fail(key, "missing") : Status::Ok();
    const double x = m->is_number() ? m->get<double>() : 0.5;
    if (!m->is_number() || x != std::floor(x) || std::fabs(x) > 1e15) {
      return WrongType(key, "a whole number", *m);
    }
    out = static_cast<int64_t>(x);
    return Status::Ok();
  }

  Status Bool(std::string_view key, bool& out) const {
    const Json* m = Find(key);
    if (!m) return Status::Ok();
    if (!m->is_boolean()) return WrongType(key, "true or false", *m);
    out = m->get<bool>();
    return Status::Ok();
  }

  // The member `key` when it is of `type` ("array", "object"); null when absent and optional.
  Result<const Json*> Member(std::string_view key, Json::value_t type, bool required = true) const {
    const Json* m = Find(key);
    if (!m) {
      if (required) return Fail(key, "missing");
      return static_cast<const Json*>(nullptr);
    }
    if (m->type() != type) return WrongType(key, std::string(Json(type).type_name()), *m);
    return m;
  }

  std::string Path(std::string_view key) const {
    return key.empty() ? path_ : path_ + "." + std::string(key);
  }

 private:
  const Json* Find(std::string_view key) const {
    if (!v_.is_object()) return nullptr;
    auto it = v_.find(key);
    return it == v_.end() ? nullptr : &*it;
  }
  Status Fail(std::string_view key, const std::string& what) const {
    return Status::DataError(Path(key) + ": " + what);
  }
  Status WrongType(std::string_view key, const std::string& want, const Json& got) const {
    return Fail(key, "expected " + want + ", found " + std::string(got.type_name()));
  }

  const Json& v_;
  std::string path_;
};

Status LengthMember(const ObjectReader& r, std::string_view key, Length& out) {
  double mm = 0;
  FDM_RETURN_IF_ERROR(r.Num(key, mm));
  out = Length::Mm(mm);
  return Status::Ok();
}

// A member holding one of an enum's names, parsed by that enum's own parser.
template <typename T>
Status EnumMember(const ObjectReader& r, std::string_view key, Result<T> (*parse)(std::string_view),
                  T& out, bool required = true) {
  std::string text;
  FDM_RETURN_IF_ERROR(r.Str(key, text, required));
  if (text.empty() && !required) return Status::Ok();
  Result<T> v = parse(text);
  if (!v) return Status::DataError(r.Path(key) + ": " + v.error().message());
  out = *v;
  return Status::Ok();
}

Status ReadMachine(const Json& v, Machine& m) {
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

Status ReadMaterial(const Json& v, Material& m) {
  ObjectReader r(v, "material");
  FDM_RETURN_IF_ERROR(r.Check({"name", "description"}));
  FDM_RETURN_IF_ERROR(r.Str("name", m.name));
  return r.Str("description", m.description, false);
}

Status ReadNozzle(const Json& v, Nozzle& n) {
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

Status ReadProfile(const Json& v, ProfileSpec& p) {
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
  return EnumMember(r, "build_style", ParseBuildStyle, p.style);
}

Status ReadMeasurement(const Json& v, const std::string& path, Measurement& m) {
  ObjectReader r(v, path);
  FDM_RETURN_IF_ERROR(r.Check({"layer_thickness_mm", "flow_mm3_per_s", "road_width_mm", "position",
                               "z_mm", "quality", "measured_at", "operator", "withdrawal"}));
  FDM_RETURN_IF_ERROR(LengthMember(r, "layer_thickness_mm", m.thickness));
  FDM_RETURN_IF_ERROR(r.Num("flow_mm3_per_s", m.flow_mm3_per_s));
  FDM_RETURN_IF_ERROR(LengthMember(r, "road_width_mm", m.width));
  FDM_RETURN_IF_ERROR(r.Str("position", m.position, false));
  std::optional<double> z;
  FDM_RETURN_IF_ERROR(r.OptNum("z_mm", z));
  if (z) m.z = Length::Mm(*z);
  FDM_RETURN_IF_ERROR(r.Str("quality", m.quality, false));
  FDM_RETURN_IF_ERROR(r.Str("measured_at", m.measured_at));
  FDM_RETURN_IF_ERROR(r.Str("operator", m.operator_name));
  FDM_ASSIGN_OR_RETURN(const Json* w, r.Member("withdrawal", Json::value_t::object, false));
  if (!w) return Status::Ok();
  ObjectReader wr(*w, r.Path("withdrawal"));
  FDM_RETURN_IF_ERROR(wr.Check({"at", "operator", "reason"}));
  Withdrawal& out = m.withdrawal.emplace();
  FDM_RETURN_IF_ERROR(wr.Str("at", out.at));
  FDM_RETURN_IF_ERROR(wr.Str("operator", out.operator_name));
  return wr.Str("reason", out.reason);
}

Status ReadRun(const Json& v, const std::string& path, ParsedDocument& p) {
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
  FDM_RETURN_IF_ERROR(EnumMember(r, "build_style", ParseBuildStyle, run.parameters.style));
  FDM_RETURN_IF_ERROR(EnumMember(r, "flow_setting", ParseFlowSetting, run.parameters.flow));
  FDM_RETURN_IF_ERROR(r.Str("notes", run.notes, false));
  FDM_ASSIGN_OR_RETURN(const Json* ms, r.Member("measurements", Json::value_t::array, false));
  std::vector<std::string> where;
  if (ms) {
    for (size_t i = 0; i < ms->size(); ++i) {
      const std::string mp = path + ".measurements[" + std::to_string(i) + "]";
      Measurement m;
      FDM_RETURN_IF_ERROR(ReadMeasurement(ms->at(i), mp, m));
      er.measurements.push_back(std::move(m));
      where.push_back(mp);
    }
  }
  p.doc.runs.push_back(std::move(er));
  p.run_where.push_back(path);
  p.measurement_where.push_back(std::move(where));
  return Status::Ok();
}

Status ReadCurve(const Json& v, const std::string& path, RawCurve& c) {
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
  FDM_ASSIGN_OR_RETURN(const Json* knots, r.Member("knots", Json::value_t::array, false));
  if (knots) {
    for (size_t i = 0; i < knots->size(); ++i) {
      ObjectReader kr(knots->at(i), path + ".knots[" + std::to_string(i) + "]");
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

Status ReadFit(const Json& v, const std::string& path, ParsedDocument& p) {
  ObjectReader r(v, path);
  FDM_RETURN_IF_ERROR(r.Check({"uid", "model", "origin", "created_at", "operator", "notes",
                               "rms_residual_mm", "points", "active", "run_uids", "curves"}));
  RawFit rf;
  rf.where = path;
  FitRecord& fit = rf.fit;
  FDM_RETURN_IF_ERROR(r.Str("uid", fit.uid));
  FDM_RETURN_IF_ERROR(EnumMember(r, "model", ParseFlowModelKind, fit.model));
  fit.origin = FitOrigin::kImport;
  FDM_RETURN_IF_ERROR(EnumMember(r, "origin", ParseFitOrigin, fit.origin, false));
  FDM_RETURN_IF_ERROR(r.Str("created_at", fit.created_at));
  FDM_RETURN_IF_ERROR(r.Str("operator", fit.operator_name));
  FDM_RETURN_IF_ERROR(r.Str("notes", fit.notes, false));
  FDM_RETURN_IF_ERROR(r.OptNum("rms_residual_mm", fit.rms_mm));
  FDM_RETURN_IF_ERROR(r.Int("points", fit.points, false));
  FDM_RETURN_IF_ERROR(r.Bool("active", fit.active));
  FDM_ASSIGN_OR_RETURN(const Json* runs, r.Member("run_uids", Json::value_t::array, false));
  if (runs) {
    for (size_t i = 0; i < runs->size(); ++i) {
      const Json& u = runs->at(i);
      if (!u.is_string()) {
        return Status::DataError(path + ".run_uids[" + std::to_string(i) + "]: expected a string");
      }
      fit.run_uids.push_back(u.get<std::string>());
    }
  }
  FDM_ASSIGN_OR_RETURN(const Json* curves, r.Member("curves", Json::value_t::array));
  for (size_t i = 0; i < curves->size(); ++i) {
    RawCurve c;
    FDM_RETURN_IF_ERROR(ReadCurve(curves->at(i), path + ".curves[" + std::to_string(i) + "]", c));
    rf.curves.push_back(std::move(c));
  }
  p.fits.push_back(std::move(rf));
  return Status::Ok();
}

Status ReadDocument(const Json& root, ParsedDocument& p) {
  ObjectReader r(root, "document");
  FDM_RETURN_IF_ERROR(
      r.Check({"format", "version", "machine", "material", "nozzle", "profile", "runs", "fits"}));
  std::string format;
  FDM_RETURN_IF_ERROR(r.Str("format", format));
  int64_t version = 0;
  FDM_RETURN_IF_ERROR(r.Int("version", version));
  if (format != kExchangeFormatName) {
    return Status::DataError("document.format: '" + format.substr(0, 40) + "' is not '" +
                             std::string(kExchangeFormatName) + "'");
  }
  if (version != kExchangeFormatVersion) {
    return Status::DataError("document.version: version " + std::to_string(version) +
                             " is not supported (this program reads version 1)");
  }
  for (auto [key, reader] : {std::pair<std::string_view, int>{"machine", 0},
                             {"material", 1},
                             {"nozzle", 2},
                             {"profile", 3}}) {
    FDM_ASSIGN_OR_RETURN(const Json* m, r.Member(key, Json::value_t::object));
    Status s = reader == 0   ? ReadMachine(*m, p.doc.machine)
               : reader == 1 ? ReadMaterial(*m, p.doc.material)
               : reader == 2 ? ReadNozzle(*m, p.doc.nozzle)
                             : ReadProfile(*m, p.doc.profile);
    FDM_RETURN_IF_ERROR(s);
  }
  FDM_ASSIGN_OR_RETURN(const Json* runs, r.Member("runs", Json::value_t::array, false));
  if (runs) {
    for (size_t i = 0; i < runs->size(); ++i) {
      FDM_RETURN_IF_ERROR(ReadRun(runs->at(i), "runs[" + std::to_string(i) + "]", p));
    }
  }
  FDM_ASSIGN_OR_RETURN(const Json* fits, r.Member("fits", Json::value_t::array, false));
  if (fits) {
    for (size_t i = 0; i < fits->size(); ++i) {
      FDM_RETURN_IF_ERROR(ReadFit(fits->at(i), "fits[" + std::to_string(i) + "]", p));
    }
  }
  return Status::Ok();
}
// "line L, column C" of byte `offset` (0-based) in `text`.
std::string Position(std::string_view text, size_t offset) {
  offset = std::min(offset, text.size());
  size_t line = 1, column = 1;
  for (size_t i = 0; i < offset; ++i) {
    if (text[i] == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
  }
  return "line " + std::to_string(line) + ", column " + std::to_string(column);
}

// nlohmann's message without its "[json.exception.parse_error.101] " name and, for a parse
// error, without its "parse error at line 1, column 38: " (the position is told in the project's
// own form).
std::string WithoutExceptionName(std::string what, bool parse_error) {
  if (!what.empty() && what.front() == '[') {
    if (const size_t close = what.find("] "); close != std::string::npos) what.erase(0, close + 2);
  }
  if (parse_error) {
    if (const size_t colon = what.find(": "); colon != std::string::npos) what.erase(0, colon + 2);
  }
  return what;
}

// Refuses nesting deeper than kMaxJsonDepth before the parser sees the text, so that a hostile
// file ("[[[[...") costs neither memory nor time for it. Brackets inside strings do not count.
Status CheckNesting(std::string_view text) {
  int depth = 0;
  bool in_string = false;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\') {
        ++i;
      } else if (c == '"') {
        in_string = false;
      }
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > kMaxJsonDepth) {
        return Status::DataError(Position(text, i) + ": nesting deeper than " +
                                 std::to_string(kMaxJsonDepth) + " levels");
      }
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return Status::Ok();
}

// Parses `text` into a tree, refusing duplicate keys in one object and deep nesting.
Result<Json> ParseJsonText(std::string_view text) {
  FDM_RETURN_IF_ERROR(CheckNesting(text));
  std::string problem;
  std::vector<std::set<std::string>> keys;  // per open object, its keys so far
  auto check = [&](int /*depth*/, Json::parse_event_t event, Json& parsed) {
    if (event == Json::parse_event_t::object_start) {
      keys.emplace_back();
    } else if (event == Json::parse_event_t::object_end && !keys.empty()) {
      keys.pop_back();
    } else if (event == Json::parse_event_t::key && !keys.empty()) {
      const std::string& key = parsed.get_ref<const std::string&>();
      if (!keys.back().insert(key).second && problem.empty()) {
        problem = "member '" + key.substr(0, 60) + "' appears twice in one object";
      }
    }
    return true;
  };
  try {
    Json root = Json::parse(text.begin(), text.end(), check);
    if (!problem.empty()) return Status::DataError(problem);
    return root;
  } catch (const Json::parse_error& e) {
    return Status::DataError(Position(text, e.byte > 0 ? e.byte - 1 : 0) + ": " +
                             WithoutExceptionName(e.what(), true));
  } catch (const Json::exception& e) {  // a number too large for a double, and the like
    return Status::DataError(WithoutExceptionName(e.what(), false));
  }
}

}  // namespace

Result<ExchangeDocument> ParseExchangeJson(std::string_view text, std::string_view source) {
  text = SkipUtf8Bom(text);
  Result<Json> root = ParseJsonText(text);
  if (!root) return root.error().WithContext(source);
  ParsedDocument p;
  Status s = ReadDocument(*root, p);
  if (!s.ok()) return s.WithContext(source);
  return Assemble(std::move(p), source);
}

std::string FormatExchangeJson(const ExchangeDocument& doc) {
  JsonWriter w;
  w.BeginObject().Member("format", kExchangeFormatName).Member("version", kExchangeFormatVersion);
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
      w.Member("operator", x.operator_name);
      if (x.withdrawal) {
        w.Key("withdrawal").BeginObject().Member("at", x.withdrawal->at);
        w.Member("operator", x.withdrawal->operator_name).Member("reason", x.withdrawal->reason);
        w.EndObject();
      }
      w.EndObject();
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
