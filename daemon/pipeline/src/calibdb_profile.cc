#include "fdm/pipeline/calibdb_profile.h"

#include "fdm/calibdb/defaults.h"

namespace fdm::pipeline {
namespace {

BuildProfile FromRecords(const std::string& name, const calibdb::Machine& machine,
                         double liquefier_c, double chamber_c, calibdb::BuildStyle style,
                         const std::string& fit_uid) {
  BuildProfile p;
  p.name = name;
  p.machine = machine.name + " (" + machine.model + ")";
  p.calibration = fit_uid;
  p.liquefier_c = liquefier_c;
  p.chamber_c = chamber_c;
  p.roads.fill = style == calibdb::BuildStyle::kContour ? roads::FillStyle::kContour
                                                        : roads::FillStyle::kRaster;
  return p;
}

}  // namespace

Result<CalibratedProfile> LoadCalibratedProfile(calibdb::CalibrationDb& db,
                                                const std::string& profile) {
  FDM_ASSIGN_OR_RETURN(const calibdb::Profile p, db.GetProfile(profile));
  FDM_ASSIGN_OR_RETURN(const calibdb::FitRecord fit, db.ActiveFit(profile));
  CalibratedProfile out;
  FDM_ASSIGN_OR_RETURN(out.flow, calibdb::LoadFlowModel(db, profile));
  out.profile = FromRecords(p.name, p.machine, p.liquefier_c, p.chamber_c, p.style, fit.uid);
  return out;
}

Result<CalibratedProfile> DefaultCalibratedProfile() {
  const calibdb::ProfileSpec spec = calibdb::DefaultProfileSpec();
  CalibratedProfile out;
  FDM_ASSIGN_OR_RETURN(out.flow,
                       calibdb::StoredFlowModel::FromCurves(spec.name, calibdb::DefaultCurves()));
  out.profile = FromRecords(spec.name, calibdb::DefaultMachine(), spec.liquefier_c, spec.chamber_c,
                            spec.style, calibdb::kDefaultFitUid);
  out.built_in = true;
  return out;
}

}  // namespace fdm::pipeline
