// The calibration endpoints: the profiles, runs and measurements of the calibration database
// fdmd plans with (the configuration's calibration_db), read-only. fdmctl calib writes them;
// here they are what an operator or a dashboard reads from the daemon.
#include <fmt/format.h>

#include "fdm/calibdb/database.h"
#include "json_input.h"
#include "route_context.h"

namespace fdm::routes::internal {
namespace {

using nlohmann::json;

Result<calibdb::CalibrationDb> OpenDb(const Context& c) {
  const std::string& path = c.config().calibration_db;
  if (path.empty()) {
    return Status::NotFound(
        "no calibration database is configured (calibration_db in fdmd's configuration): fdmd "
        "plans with the built-in defaults");
  }
  calibdb::OpenOptions open;
  open.mode = calibdb::OpenMode::kReadOnly;
  Result<calibdb::CalibrationDb> db = calibdb::CalibrationDb::Open(path, open);
  if (!db) return db.error().WithContext(path);
  return db;
}

json RunJson(const calibdb::CalibrationRun& r) {
  return {{"id", r.id},
          {"uid", r.uid},
          {"profile", r.profile},
          {"created_at", r.created_at},
          {"operator", r.operator_name},
          {"parameters", calibdb::FormatParameterSet(r.parameters)},
          {"notes", r.notes},
          {"measurements", r.measurements}};
}

Reply ListProfiles(const Context& c, const api::Request& request) {
  FDM_RETURN_IF_ERROR(CheckQuery(request, {}));
  FDM_ASSIGN_OR_RETURN(calibdb::CalibrationDb db, OpenDb(c));
  FDM_ASSIGN_OR_RETURN(const std::vector<calibdb::Profile> profiles, db.ListProfiles());
  json out = json::array();
  for (const calibdb::Profile& p : profiles) {
    json fit = nullptr;
    if (Result<calibdb::FitRecord> f = db.ActiveFit(p.name)) {
      fit = {{"id", f->id},
             {"uid", f->uid},
             {"created_at", f->created_at},
             {"points", f->points},
             {"thicknesses_mm", json::array()}};
      for (const calibdb::StoredCurve& curve : f->curves) {
        fit["thicknesses_mm"].push_back(curve.curve.thickness().mm());
      }
      if (f->rms_mm) fit["rms_mm"] = *f->rms_mm;
    }
    out.push_back({{"name", p.name},
                   {"machine", p.machine.name},
                   {"material", p.material.name},
                   {"nozzle", p.nozzle.name},
                   {"liquefier_c", p.liquefier_c},
                   {"chamber_c", p.chamber_c},
                   {"head_speed_mm_s", p.head_speed_mm_per_s},
                   {"active_fit", std::move(fit)}});
  }
  return api::Response::Json({{"profiles", std::move(out)}});
}

Reply ListRuns(const Context& c, const api::Request& request) {
  FDM_RETURN_IF_ERROR(CheckQuery(request, {"profile"}));
  FDM_ASSIGN_OR_RETURN(calibdb::CalibrationDb db, OpenDb(c));
  std::vector<std::string> profiles;
  if (std::optional<std::string_view> p = request.Query("profile")) {
    FDM_RETURN_IF_ERROR(CheckName(*p, "the profile"));
    profiles.emplace_back(*p);
  } else {
    FDM_ASSIGN_OR_RETURN(const std::vector<calibdb::Profile> all, db.ListProfiles());
    for (const calibdb::Profile& each : all) profiles.push_back(each.name);
  }
  json out = json::array();
  for (const std::string& p : profiles) {
    FDM_ASSIGN_OR_RETURN(const std::vector<calibdb::CalibrationRun> runs, db.ListRuns(p));
    for (const calibdb::CalibrationRun& r : runs) out.push_back(RunJson(r));
  }
  return api::Response::Json({{"runs", std::move(out)}});
}

Reply GetRun(const Context& c, const api::Request& request) {
  FDM_RETURN_IF_ERROR(CheckQuery(request, {}));
  FDM_ASSIGN_OR_RETURN(const int64_t id, ParseId(request.Param("id"), "the run id"));
  FDM_ASSIGN_OR_RETURN(calibdb::CalibrationDb db, OpenDb(c));
  FDM_ASSIGN_OR_RETURN(const calibdb::CalibrationRun run, db.GetRun(id));
  FDM_ASSIGN_OR_RETURN(const std::vector<calibdb::Measurement> ms, db.ListMeasurements(id));
  json out = RunJson(run);
  json list = json::array();
  for (const calibdb::Measurement& m : ms) {
    json j = {{"id", m.id},
              {"thickness_mm", m.thickness.mm()},
              {"flow_mm3_s", m.flow_mm3_per_s},
              {"width_mm", m.width.mm()},
              {"position", m.position},
              {"quality", m.quality},
              {"measured_at", m.measured_at},
              {"operator", m.operator_name},
              {"withdrawn", m.withdrawal.has_value()}};
    if (m.z) j["z_mm"] = m.z->mm();
    list.push_back(std::move(j));
  }
  out["measurement_list"] = std::move(list);
  return api::Response::Json(std::move(out));
}

}  // namespace

Status AddCalibrationRoutes(api::Router& router, const std::shared_ptr<const Context>& context) {
  FDM_RETURN_IF_ERROR(Add(router, "GET", "/v1/calibration/profiles", context, ListProfiles));
  FDM_RETURN_IF_ERROR(Add(router, "GET", "/v1/calibration/runs", context, ListRuns));
  return Add(router, "GET", "/v1/calibration/runs/{id}", context, GetRun);
}

}  // namespace fdm::routes::internal
