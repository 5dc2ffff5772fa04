#include "calibration_recorder.h"

#include <fmt/format.h>

#include "fdm/calibdb/calibration_block.h"
#include "fdm/calibdb/database.h"

namespace fdm::fdmd {
namespace {

Status NoDatabase() {
  return Status::FailedPrecondition(
      "fdmd has no calibration_db configured, so it cannot record the machine's measurements: "
      "set calibration_db in its configuration, or build the block without recording and "
      "measure it by hand");
}

}  // namespace

Status CalibrationRecorder::CheckRun(int64_t run) {
  if (database_.empty()) return NoDatabase();
  calibdb::OpenOptions open;
  open.mode = calibdb::OpenMode::kReadOnly;
  FDM_ASSIGN_OR_RETURN(calibdb::CalibrationDb db, calibdb::CalibrationDb::Open(database_, open));
  Result<calibdb::CalibrationRun> found = db.GetRun(run);
  if (!found && found.error().code() == StatusCode::kNotFound) {
    return Status::NotFound(
        fmt::format("calibration run {} is not in fdmd's calibration database {}", run, database_));
  }
  return found.status();
}

Result<std::vector<int64_t>> CalibrationRecorder::Record(int64_t run,
                                                         const std::vector<GaugedRoad>& roads,
                                                         std::string_view actor, size_t& skipped) {
  if (database_.empty()) return NoDatabase();
  skipped = 0;
  std::vector<calibdb::Measurement> measurements;
  measurements.reserve(roads.size());
  for (const GaugedRoad& g : roads) {
    const hwlink::MeasuredRoad& r = g.road;
    Result<Length> layer = calibdb::BlockLayerFor(Length::Mm(r.thickness_um / 1000.0));
    if (!layer || r.measured_width_um == 0 || r.flow_nl_s == 0) {
      ++skipped;
      continue;
    }
    calibdb::Measurement m;
    m.run_id = run;
    m.thickness = *layer;
    m.flow_mm3_per_s = r.flow_nl_s / 1000.0;
    m.width = Length::Mm(r.measured_width_um / 1000.0);
    m.z = Length::Mm(r.z_um / 1000.0);
    m.position = fmt::format("z step {}, program command {} (commanded width {:.3f} mm)",
                             g.z_step + 1, g.program_index, r.commanded_width_um / 1000.0);
    measurements.push_back(std::move(m));
  }
  if (measurements.empty()) return std::vector<int64_t>{};
  FDM_ASSIGN_OR_RETURN(calibdb::CalibrationDb db, calibdb::CalibrationDb::Open(database_));
  return db.AddMeasurements(run, measurements, actor);
}

}  // namespace fdm::fdmd
