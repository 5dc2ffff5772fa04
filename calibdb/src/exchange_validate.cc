#include <algorithm>
#include <cmath>
#include <set>

#include "exchange_parsed.h"
#include "validate.h"

namespace fdm::calibdb {

Status BadInput(std::string_view source, std::string_view where, const Status& s) {
  return Status::DataError(std::string(source) + ": " + std::string(where) + ": " + s.message());
}

namespace {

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

}  // namespace

Result<ExchangeDocument> Assemble(ParsedDocument p, std::string_view source) {
  ExchangeDocument& doc = p.doc;
  if (Status s = CheckMachine(doc.machine); !s.ok()) return BadInput(source, "machine", s);
  if (Status s = CheckMaterial(doc.material); !s.ok()) return BadInput(source, "material", s);
  if (Status s = CheckNozzle(doc.nozzle); !s.ok()) return BadInput(source, "nozzle", s);
  if (Status s = CheckProfile(doc.profile, doc.machine); !s.ok())
    return BadInput(source, "profile", s);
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
      return BadInput(source, p.run_where[i], s);
    }
    if (!run_uids.insert(run.uid).second) {
      return BadInput(source, p.run_where[i], Status::InvalidArgument("run " + run.uid + " twice"));
    }
    for (size_t k = 0; k < doc.runs[i].measurements.size(); ++k) {
      Measurement& m = doc.runs[i].measurements[k];
      Status s = CheckMeasurement(m, doc.nozzle);
      if (s.ok() && (m.measured_at.empty() || m.operator_name.empty())) {
        s = Status::InvalidArgument("a measurement needs its time and operator");
      }
      if (!s.ok()) return BadInput(source, p.measurement_where[i][k], s);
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
    if (!s.ok()) return BadInput(source, rf.where, s);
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
      if (!cs.ok()) return BadInput(source, c.where, cs);
      Result<FlowCurve> curve = BuildCurve(c, fit.model, doc.profile.head_speed_mm_per_s);
      if (!curve) return BadInput(source, c.where, curve.error());
      if (Status fs = CheckCurveFloors(*curve); !fs.ok()) return BadInput(source, c.where, fs);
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

}  // namespace fdm::calibdb
