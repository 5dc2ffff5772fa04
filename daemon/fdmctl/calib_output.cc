#include "calib_output.h"

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include <algorithm>

namespace fdm::cli {
namespace {

using calibdb::FlowModelKind;

constexpr double kMm3PerIn3 = kMillimetresPerInch * kMillimetresPerInch * kMillimetresPerInch;

std::string Pad(std::string s, size_t width) {
  if (s.size() < width) s.resize(width, ' ');
  return s;
}

std::string Temp(double c) { return fmt::format("{:g} C", c); }

}  // namespace

std::string Len(Length length, LengthUnit unit, int extra_decimals) {
  return FormatLength(length, unit, 4 + extra_decimals);
}

std::string FlowUnit(LengthUnit unit) { return unit == LengthUnit::kInch ? "in3/s" : "mm3/s"; }

std::string Flow(double flow_mm3_per_s, LengthUnit unit) {
  if (unit == LengthUnit::kInch) return fmt::format("{:.3e}in3/s", flow_mm3_per_s / kMm3PerIn3);
  return fmt::format("{:.4g}mm3/s", flow_mm3_per_s);
}

namespace {

bool EndsWith(std::string_view s, std::string_view suffix) {
  return s.size() > suffix.size() && s.substr(s.size() - suffix.size()) == suffix;
}

std::string DetailValue(std::string_view key, const nlohmann::json& v, LengthUnit unit,
                        std::string& name) {
  name = std::string(key);
  if (v.is_number()) {
    const double x = v.get<double>();
    if (EndsWith(key, "_mm3_per_s")) {
      name.resize(name.size() - 10);
      return Flow(x, unit);
    }
    if (EndsWith(key, "_mm_per_s")) {
      name.resize(name.size() - 9);
      return unit == LengthUnit::kInch ? fmt::format("{:.4g}in/s", x / kMillimetresPerInch)
                                       : fmt::format("{:.4g}mm/s", x);
    }
    if (EndsWith(key, "_mm")) {
      name.resize(name.size() - 3);
      return Len(Length::Mm(x), unit, 2);
    }
    if (EndsWith(key, "_c")) {
      name.resize(name.size() - 2);
      return Temp(x);
    }
    return v.is_number_integer() ? std::to_string(v.get<int64_t>()) : fmt::format("{:g}", x);
  }
  if (v.is_string()) return v.get<std::string>();
  if (v.is_null()) return "none";
  if (v.is_array()) {
    std::string out;
    for (const nlohmann::json& e : v) {
      std::string ignored;
      if (!out.empty()) out += ",";
      out += DetailValue("", e, unit, ignored);
    }
    return out.empty() ? "none" : out;
  }
  return v.dump();
}

}  // namespace

std::string FormatAuditDetails(std::string_view details_json, LengthUnit unit) {
  const nlohmann::json doc = nlohmann::json::parse(details_json, nullptr, false);
  if (doc.is_discarded() || !doc.is_object()) return std::string(details_json);
  std::string out;
  for (const auto& [key, value] : doc.items()) {
    std::string name;
    std::string text = DetailValue(key, value, unit, name);
    if (!out.empty()) out += "  ";
    out += name + " " + text;
  }
  return out;
}

std::string FormatProfile(const calibdb::Profile& p, LengthUnit unit) {
  std::string out = "profile " + p.name + "\n";
  out += "  machine   " + p.machine.name + " (" + p.machine.model + ")\n";
  out += "  material  " + p.material.name +
         (p.material.description.empty() ? "" : " (" + p.material.description + ")") + "\n";
  out += "  nozzle    " + p.nozzle.name + ", tip " + Len(p.nozzle.tip_diameter, unit) +
         ", layers " + Len(p.nozzle.min_layer, unit) + " to " + Len(p.nozzle.max_layer, unit) +
         ", roads " + Len(p.nozzle.min_road_width, unit) + " to " +
         Len(p.nozzle.max_road_width, unit) + "\n";
  out += "  liquefier " + Temp(p.liquefier_c) + ", chamber " + Temp(p.chamber_c) + ", head speed " +
         Len(Length::Mm(p.head_speed_mm_per_s), unit) + "/s, " +
         std::string(calibdb::BuildStyleName(p.style)) + "\n";
  return out;
}

std::string FormatRun(const calibdb::CalibrationRun& r) {
  std::string out = "run " + std::to_string(r.id) + " (uid " + r.uid + ")\n";
  out += "  profile        " + r.profile + "\n";
  out += "  parameter set  " + calibdb::FormatParameterSet(r.parameters) + "\n";
  out += "  created        " + r.created_at + " by " + r.operator_name + "\n";
  if (!r.notes.empty()) out += "  notes          " + r.notes + "\n";
  out += "  measurements   " + std::to_string(r.measurements) + "\n";
  return out;
}

std::string FormatPlan(const calibdb::CalibrationBlockPlan& plan, const slicer::FlowModel* model,
                       LengthUnit unit) {
  std::string out = "calibration block " + Len(plan.size_x, unit) + " x " + Len(plan.size_y, unit) +
                    " x " + Len(plan.size_z, unit) + ", " + std::to_string(plan.layers.size()) +
                    " layers, bottom to top:\n";
  out += "  band  thickness  layers  z from     z to       road width  flow\n";
  double base = 0.0;
  for (size_t b = 0; b < plan.bands.size(); ++b) {
    const calibdb::LayerBand& band = plan.bands[b];
    const double top = base + band.layers * band.thickness.mm();
    std::string flow = "-";
    if (model) {
      Result<double> q = model->FlowRate(band.thickness, band.road_width);
      Result<slicer::WidthRange> r = model->RoadWidthRange(band.thickness);
      flow = q   ? Flow(*q, unit)
             : r ? "outside " + Len(r->min, unit, 2) + " to " + Len(r->max, unit, 2)
                 : "no curve at this thickness";
    }
    out += "  " + Pad(std::to_string(b + 1), 6) + Pad(Len(band.thickness, unit), 11) +
           Pad(std::to_string(band.layers), 8) + Pad(Len(Length::Mm(base), unit), 11) +
           Pad(Len(Length::Mm(top), unit), 11) + Pad(Len(band.road_width, unit), 12) + flow + "\n";
    base = top;
  }
  return out;
}

std::string FormatMeasurements(const std::vector<calibdb::Measurement>& ms, LengthUnit unit) {
  if (ms.empty()) return "no measurements yet\n";
  std::string out = "  id     thickness  flow           width      z          position / quality\n";
  for (const calibdb::Measurement& m : ms) {
    std::string note = m.position;
    if (!m.quality.empty()) note += (note.empty() ? "" : "; ") + m.quality;
    if (m.withdrawal) {
      note += (note.empty() ? "" : "; ") + std::string("WITHDRAWN ") + m.withdrawal->at + " by " +
              m.withdrawal->operator_name + ": " + m.withdrawal->reason;
    }
    out += "  " + Pad(std::to_string(m.id), 7) + Pad(Len(m.thickness, unit), 11) +
           Pad(Flow(m.flow_mm3_per_s, unit), 15) + Pad(Len(m.width, unit), 11) +
           Pad(m.z ? Len(*m.z, unit) : "-", 11) + note + "\n";
  }
  return out;
}

std::string FormatReference(const std::vector<calibdb::Machine>& machines,
                            const std::vector<calibdb::Material>& materials,
                            const std::vector<calibdb::Nozzle>& nozzles, LengthUnit unit) {
  std::string out = "\nmachines:\n";
  for (const calibdb::Machine& m : machines) {
    out += fmt::format("  {} {} ({} x {} x {}, liquefier up to {}, chamber up to {})\n",
                       Pad(m.name, 12), m.model, Len(m.envelope_x, unit), Len(m.envelope_y, unit),
                       Len(m.envelope_z, unit), Temp(m.max_liquefier_c), Temp(m.max_chamber_c));
  }
  out += "materials:\n";
  for (const calibdb::Material& m : materials) {
    out += "  " + Pad(m.name, 12) + " " + m.description + "\n";
  }
  out += "nozzles:\n";
  for (const calibdb::Nozzle& n : nozzles) {
    out += fmt::format("  {} tip {}, layers {} to {}, roads {} to {}\n", Pad(n.name, 12),
                       Len(n.tip_diameter, unit), Len(n.min_layer, unit), Len(n.max_layer, unit),
                       Len(n.min_road_width, unit), Len(n.max_road_width, unit));
  }
  return out;
}

std::string FormatFit(const calibdb::FitRecord& fit, LengthUnit unit) {
  std::string out = "fit " + std::to_string(fit.id) + " of profile " + fit.profile + ": " +
                    std::string(calibdb::FlowModelKindName(fit.model)) + ", " +
                    std::string(calibdb::FitOriginName(fit.origin)) + ", " +
                    (fit.active ? "ACTIVE" : "not active") + "\n";
  out += "  stored " + fit.created_at + " by " + fit.operator_name + " (uid " + fit.uid + ")\n";
  if (fit.origin == calibdb::FitOrigin::kDefault) {
    out += "  DEFAULTS, not measurements: derived from volume conservation and vendor limits\n";
  }
  if (!fit.notes.empty()) out += "  notes: " + fit.notes + "\n";
  if (fit.rms_mm) {
    out += "  " + std::to_string(fit.points) + " points, rms residual " +
           Len(Length::Mm(*fit.rms_mm), unit, 1) + "\n";
  }
  if (!fit.run_uids.empty()) {
    out += "  from runs";
    for (const std::string& u : fit.run_uids) out += " " + u;
    out += "\n";
  }
  if (fit.model == FlowModelKind::kContinuous && !fit.curves.empty()) {
    const calibdb::ContinuousCoefficients& k = fit.curves.front().curve.coefficients();
    out += fmt::format(
        "  w = (Q / (h v)) (k0 + k1 h) + c0 + c1 h with k0 = {:.6g}, k1 = {:.6g}/mm, "
        "c0 = {:.6g}mm, c1 = {:.6g}\n",
        k.k0, k.k1_per_mm, k.c0_mm, k.c1);
  }
  const std::string u(LengthUnitSymbol(unit));
  out += "  " + Pad("thickness (" + u + ")", 16) + Pad("valid widths (" + u + ")", 27) +
         Pad("flows (" + FlowUnit(unit) + ")", 35) + Pad("points", 8) +
         Pad("rms resid. (" + u + ")", 18) + "max resid. (" + u + ")\n";
  for (const calibdb::StoredCurve& sc : fit.curves) {
    const calibdb::FlowCurve& c = sc.curve;
    // Ranges with two more digits than lengths elsewhere, so a bound shows where it lies.
    std::string row =
        "  " + Pad(Len(c.thickness(), unit), 16) +
        Pad(Len(c.min_width(), unit, 2) + " to " + Len(c.max_width(), unit, 2), 27) +
        Pad(Flow(c.min_flow_mm3_per_s(), unit) + " to " + Flow(c.max_flow_mm3_per_s(), unit), 35);
    if (sc.residual) {
      row += Pad(std::to_string(sc.residual->points), 8) +
             Pad(Len(Length::Mm(sc.residual->rms_mm), unit, 1), 18) +
             Len(Length::Mm(sc.residual->max_abs_mm), unit, 1);
    } else {
      row += "-";
    }
    out += row + "\n";
  }
  return out;
}

std::string FormatSteps(const std::vector<calibdb::ThicknessStep>& steps, LengthUnit unit) {
  if (steps.empty()) return "  (one thickness: no steps)\n";
  std::string out =
      "  width step between adjacent thicknesses at equal commanded width (mean residual of the "
      "upper minus the lower):\n";
  for (const calibdb::ThicknessStep& s : steps) {
    out += "  " + Len(s.lower, unit) + " -> " + Len(s.upper, unit) + "  ";
    if (!s.measured) {
      out += "no measurements at both thicknesses: no step to state\n";
      continue;
    }
    out += fmt::format("step {:+.{}f}{} (mean residuals {} over {} points, {} over {})\n",
                       s.step.In(unit), unit == LengthUnit::kInch ? 5 : 4, LengthUnitSymbol(unit),
                       Len(s.lower_bias, unit, 1), s.lower_points, Len(s.upper_bias, unit, 1),
                       s.upper_points);
  }
  return out;
}

namespace {
bool Contains(const std::vector<int64_t>& ids, int64_t id) {
  return std::find(ids.begin(), ids.end(), id) != ids.end();
}
}  // namespace

std::string FormatResiduals(const calibdb::ResidualReport& r, const std::vector<int64_t>& left_out,
                            LengthUnit unit) {
  if (r.rows.empty()) return "";
  const std::string u(LengthUnitSymbol(unit));
  std::string out = fmt::format(
      "  residuals (measured - fitted); flagged beyond {:g} robust deviations, |r - median| > "
      "{}:\n",
      calibdb::kOutlierZ, Len(r.bound, unit, 1));
  out += "  " + Pad("id", 7) + Pad("thickness (" + u + ")", 16) +
         Pad("flow (" + std::string(unit == LengthUnit::kInch ? "in3/s" : "mm3/s") + ")", 15) +
         Pad("width (" + u + ")", 13) + Pad("fitted (" + u + ")", 14) +
         Pad("residual (" + u + ")", 16) + "z\n";
  for (const calibdb::MeasurementResidual& m : r.rows) {
    std::string row = "  " + Pad(std::to_string(m.measurement_id), 7) +
                      Pad(Len(m.thickness, unit), 16) + Pad(Flow(m.flow_mm3_per_s, unit), 15) +
                      Pad(Len(m.width, unit), 13);
    if (!m.fitted) {
      out += row + "no curve at this thickness\n";
      continue;
    }
    row +=
        Pad(Len(m.predicted, unit), 14) +
        Pad(fmt::format("{:+.{}f}", m.residual.In(unit), unit == LengthUnit::kInch ? 5 : 4), 16) +
        fmt::format("{:+.1f}", m.z);
    if (m.flagged)
      row += Contains(left_out, m.measurement_id) ? "  FLAGGED, left out" : "  FLAGGED";
    out += row + "\n";
  }
  if (!r.flagged_ids.empty()) {
    out += "  flagged as outliers: measurements";
    for (int64_t id : r.flagged_ids) out += " " + std::to_string(id);
    out +=
        left_out.empty() ? " (check them; withdraw a wrong one, or fit --exclude-flagged)\n" : "\n";
  }
  return out;
}

void WriteProfileJson(JsonWriter& w, const calibdb::Profile& p) {
  w.BeginObject().Member("id", p.id).Member("name", p.name);
  w.Member("machine", p.machine.name).Member("material", p.material.name);
  w.Member("nozzle", p.nozzle.name).Member("nozzle_tip_mm", p.nozzle.tip_diameter.mm());
  w.Member("min_layer_mm", p.nozzle.min_layer.mm()).Member("max_layer_mm", p.nozzle.max_layer.mm());
  w.Member("min_road_width_mm", p.nozzle.min_road_width.mm());
  w.Member("max_road_width_mm", p.nozzle.max_road_width.mm());
  w.Member("liquefier_c", p.liquefier_c).Member("chamber_c", p.chamber_c);
  w.Member("head_speed_mm_per_s", p.head_speed_mm_per_s);
  w.Member("build_style", calibdb::BuildStyleName(p.style)).Member("created_at", p.created_at);
  w.EndObject();
}

void WriteRunJson(JsonWriter& w, const calibdb::CalibrationRun& r) {
  w.BeginObject().Member("id", r.id).Member("uid", r.uid).Member("profile", r.profile);
  w.Member("parameter_set", calibdb::FormatParameterSet(r.parameters));
  w.Member("liquefier_c", r.parameters.liquefier_c).Member("chamber_c", r.parameters.chamber_c);
  w.Member("build_style", calibdb::BuildStyleName(r.parameters.style));
  w.Member("flow_setting", calibdb::FlowSettingName(r.parameters.flow));
  w.Member("created_at", r.created_at).Member("operator", r.operator_name);
  w.Member("notes", r.notes).Member("measurements", r.measurements).EndObject();
}

void WritePlanJson(JsonWriter& w, const calibdb::CalibrationBlockPlan& plan,
                   const slicer::FlowModel* model) {
  w.BeginObject().Member("size_x_mm", plan.size_x.mm()).Member("size_y_mm", plan.size_y.mm());
  w.Member("size_z_mm", plan.size_z.mm()).Key("bands").BeginArray();
  for (const calibdb::LayerBand& b : plan.bands) {
    w.BeginObject().Member("thickness_mm", b.thickness.mm()).Member("layers", b.layers);
    w.Member("road_width_mm", b.road_width.mm()).Key("flow_mm3_per_s");
    Result<double> q = model ? model->FlowRate(b.thickness, b.road_width)
                             : Result<double>(Status::NotFound("no model"));
    if (q) {
      w.Number(*q);
    } else {
      w.Null();
    }
    w.EndObject();
  }
  w.EndArray().Key("layers").BeginArray();
  for (const calibdb::PlannedLayer& l : plan.layers) {
    w.BeginObject().Member("z_top_mm", l.z_top.mm()).Member("thickness_mm", l.thickness.mm());
    w.Member("band", l.band).EndObject();
  }
  w.EndArray().EndObject();
}

void WriteMeasurementJson(JsonWriter& w, const calibdb::Measurement& m) {
  w.BeginObject().Member("id", m.id).Member("run_id", m.run_id);
  w.Member("layer_thickness_mm", m.thickness.mm()).Member("flow_mm3_per_s", m.flow_mm3_per_s);
  w.Member("road_width_mm", m.width.mm()).Member("position", m.position).Key("z_mm");
  if (m.z) {
    w.Number(m.z->mm());
  } else {
    w.Null();
  }
  w.Member("quality", m.quality).Member("measured_at", m.measured_at);
  w.Member("operator", m.operator_name).Key("withdrawal");
  if (m.withdrawal) {
    w.BeginObject().Member("at", m.withdrawal->at).Member("operator", m.withdrawal->operator_name);
    w.Member("reason", m.withdrawal->reason).EndObject();
  } else {
    w.Null();
  }
  w.EndObject();
}

void WriteMachineJson(JsonWriter& w, const calibdb::Machine& m) {
  w.BeginObject().Member("id", m.id).Member("name", m.name).Member("model", m.model);
  w.Member("envelope_x_mm", m.envelope_x.mm()).Member("envelope_y_mm", m.envelope_y.mm());
  w.Member("envelope_z_mm", m.envelope_z.mm()).Member("max_liquefier_c", m.max_liquefier_c);
  w.Member("max_chamber_c", m.max_chamber_c).EndObject();
}

void WriteMaterialJson(JsonWriter& w, const calibdb::Material& m) {
  w.BeginObject().Member("id", m.id).Member("name", m.name);
  w.Member("description", m.description).EndObject();
}

void WriteNozzleJson(JsonWriter& w, const calibdb::Nozzle& n) {
  w.BeginObject().Member("id", n.id).Member("name", n.name);
  w.Member("tip_diameter_mm", n.tip_diameter.mm()).Member("min_layer_mm", n.min_layer.mm());
  w.Member("max_layer_mm", n.max_layer.mm()).Member("min_road_width_mm", n.min_road_width.mm());
  w.Member("max_road_width_mm", n.max_road_width.mm()).EndObject();
}

void WriteFitJson(JsonWriter& w, const calibdb::FitRecord& fit) {
  w.BeginObject().Member("id", fit.id).Member("uid", fit.uid).Member("profile", fit.profile);
  w.Member("model", calibdb::FlowModelKindName(fit.model));
  w.Member("origin", calibdb::FitOriginName(fit.origin)).Member("active", fit.active);
  w.Member("created_at", fit.created_at).Member("operator", fit.operator_name);
  w.Member("notes", fit.notes).Member("points", fit.points).Key("rms_residual_mm");
  if (fit.rms_mm) {
    w.Number(*fit.rms_mm);
  } else {
    w.Null();
  }
  w.Key("run_uids").BeginArray();
  for (const std::string& u : fit.run_uids) w.String(u);
  w.EndArray().Key("curves").BeginArray();
  for (const calibdb::StoredCurve& sc : fit.curves) {
    const calibdb::FlowCurve& c = sc.curve;
    w.BeginObject().Member("layer_thickness_mm", c.thickness().mm());
    w.Member("min_width_mm", c.min_width().mm()).Member("max_width_mm", c.max_width().mm());
    w.Member("min_flow_mm3_per_s", c.min_flow_mm3_per_s());
    w.Member("max_flow_mm3_per_s", c.max_flow_mm3_per_s());
    if (c.kind() == FlowModelKind::kContinuous) {
      const calibdb::ContinuousCoefficients& k = c.coefficients();
      w.Member("k0", k.k0).Member("k1_per_mm", k.k1_per_mm).Member("c0_mm", k.c0_mm);
      w.Member("c1", k.c1);
    } else {
      w.Key("knots").BeginArray();
      for (const calibdb::FlowKnot& kn : c.knots()) {
        w.BeginObject().Member("flow_mm3_per_s", kn.flow_mm3_per_s);
        w.Member("road_width_mm", kn.width_mm).EndObject();
      }
      w.EndArray();
    }
    if (sc.residual) {
      w.Member("points", sc.residual->points).Member("rms_residual_mm", sc.residual->rms_mm);
      w.Member("max_residual_mm", sc.residual->max_abs_mm);
    }
    w.EndObject();
  }
  w.EndArray().EndObject();
}

void WriteStepsJson(JsonWriter& w, const std::vector<calibdb::ThicknessStep>& steps) {
  w.BeginArray();
  for (const calibdb::ThicknessStep& s : steps) {
    w.BeginObject().Member("lower_mm", s.lower.mm()).Member("upper_mm", s.upper.mm());
    w.Member("measured", s.measured).Member("lower_points", s.lower_points);
    w.Member("upper_points", s.upper_points);
    if (s.measured) {
      w.Member("lower_mean_residual_mm", s.lower_bias.mm());
      w.Member("upper_mean_residual_mm", s.upper_bias.mm()).Member("step_mm", s.step.mm());
    }
    w.EndObject();
  }
  w.EndArray();
}

void WriteResidualsJson(JsonWriter& w, const calibdb::ResidualReport& r,
                        const std::vector<int64_t>& left_out) {
  w.BeginObject().Member("median_mm", r.median.mm()).Member("mad_mm", r.mad.mm());
  w.Member("bound_mm", r.bound.mm()).Member("z_limit", calibdb::kOutlierZ);
  w.Key("flagged").BeginArray();
  for (int64_t id : r.flagged_ids) w.Int(id);
  w.EndArray().Key("left_out").BeginArray();
  for (int64_t id : left_out) w.Int(id);
  w.EndArray().Key("measurements").BeginArray();
  for (const calibdb::MeasurementResidual& m : r.rows) {
    w.BeginObject().Member("measurement_id", m.measurement_id);
    w.Member("layer_thickness_mm", m.thickness.mm()).Member("flow_mm3_per_s", m.flow_mm3_per_s);
    w.Member("road_width_mm", m.width.mm()).Member("fitted", m.fitted);
    if (m.fitted) {
      w.Member("predicted_width_mm", m.predicted.mm()).Member("residual_mm", m.residual.mm());
      w.Member("z", m.z).Member("flagged", m.flagged);
    }
    w.EndObject();
  }
  w.EndArray().EndObject();
}

}  // namespace fdm::cli
