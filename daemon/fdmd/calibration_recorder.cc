#include "calibration_recorder.h"

#include <fmt/format.h>

#include <chrono>
#include <filesystem>
#include <iterator>

#include "fdm/common/atomic_file.h"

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

Result<std::string> CalibrationRecorder::Keep(int64_t run, const std::vector<GaugedRoad>& roads,
                                              const std::string& directory,
                                              std::string_view machine) {
  std::error_code ec;
  std::filesystem::create_directories(directory, ec);
  if (ec) {
    return Status::IoError(fmt::format("{}: cannot make the folder: {}", directory, ec.message()));
  }
  const int64_t now_ms = std::chrono::duration_cast<std::chrono::milliseconds>(
                             std::chrono::system_clock::now().time_since_epoch())
                             .count();
  const std::string path = fmt::format("{}/run-{}-{}-{}.csv", directory, run, machine, now_ms);
  std::string text = fmt::format(
      "# the road gauge measurements of machine {} for calibration run {}, not recorded;\n"
      "# record them with: fdmctl calib measure {} --file {}\n"
      "thickness_mm,flow_mm3_per_s,width_mm,z_mm,position\n",
      machine, run, run, path);
  for (const GaugedRoad& g : roads) {
    const hwlink::MeasuredRoad& r = g.road;
    Result<Length> layer = calibdb::BlockLayerFor(Length::Mm(r.thickness_um / 1000.0));
    const double thickness_mm = layer ? layer->mm() : r.thickness_um / 1000.0;
    fmt::format_to(std::back_inserter(text),
                   "{:.6f},{:.3f},{:.3f},{:.3f},\"z step {}, program command {}\"\n", thickness_mm,
                   r.flow_nl_s / 1000.0, r.measured_width_um / 1000.0, r.z_um / 1000.0,
                   g.z_step + 1, g.program_index);
  }
  FDM_RETURN_IF_ERROR(WriteFileAtomically(path, text));
  return path;
}

}  // namespace fdm::fdmd
