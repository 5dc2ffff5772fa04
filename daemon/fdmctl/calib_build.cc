#include "calib_build.h"

#include <chrono>
#include <thread>

#include <fmt/format.h>

#include "drive_client.h"

namespace fdm::cli {
namespace {

using Clock = std::chrono::steady_clock;

// Waits for fdmd to have recorded (or given up on) the machine's measurements of the block that
// ends at `end_index`. None when fdmd shows no record of it.
Result<std::optional<CalibrationView>> WaitForMeasurements(DriveClient& client, uint64_t end_index,
                                                           int64_t run) {
  const auto give_up = Clock::now() + std::chrono::seconds(60);
  while (true) {
    FDM_ASSIGN_OR_RETURN(const MachineView m, client.Machine());
    if (!m.calibration || m.calibration->run != run || m.calibration->end_index != end_index) {
      return std::optional<CalibrationView>();
    }
    const std::string& state = m.calibration->state;
    if (state != "building" && state != "collecting") return m.calibration;
    if (Clock::now() >= give_up) {
      return Status::Unavailable(fmt::format(
          "fdmd was still collecting the machine's measurements after 60 s ({}); 'fdmctl calib "
          "show --run {}' shows what it recorded",
          m.calibration->message, run));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
}

}  // namespace

Status BuildCalibrationBlock(const hwlink::ProgramFile& program, const CalibrationBuild& build) {
  const std::string command = "fdmctl calib build";
  const std::string label = fmt::format("the block of run {}", build.run);
  FDM_ASSIGN_OR_RETURN(const std::vector<uint8_t> bytes, hwlink::EncodeProgramFile(program));
  DriveClient client(build.socket, build.machine);
  FDM_ASSIGN_OR_RETURN(
      const UploadedProgram uploaded,
      client.UploadProgram({reinterpret_cast<const char*>(bytes.data()), bytes.size()}, label));
  fmt::print("{} uploaded as program {}: {} commands, {} z steps, about {:.0f} s\n", label,
             uploaded.hash, uploaded.commands, uploaded.z_steps, uploaded.estimated_s);
  WaitOptions options;
  options.program = true;
  nlohmann::json op = {{"op", "program"}, {"program", uploaded.hash}};
  if (build.record) op["calibration_run"] = build.run;
  Result<DriveQueued> queued = Perform(client, op, build.wait, options, command);
  if (!queued && build.record && queued.error().code() == StatusCode::kFailedPrecondition &&
      queued.error().message().find("calibration_db") != std::string::npos) {
    return Status::FailedPrecondition(queued.error().message() +
                                      " (--no-record builds the block without recording)");
  }
  FDM_RETURN_IF_ERROR(queued);
  const std::string db = fmt::format("--db {}", build.db_path);
  fmt::print("{}{} on {}: {} roads in {} z steps.\n", label,
             build.wait ? " is built" : " is queued", build.machine, program.header.totals.roads,
             program.layers.size());
  if (build.wait && build.record) {
    FDM_ASSIGN_OR_RETURN(const std::optional<CalibrationView> rec,
                         WaitForMeasurements(client, queued->end_index, build.run));
    if (rec && rec->state == "recorded") {
      fmt::print(
          "fdmd recorded {} measurements from {}'s road gauge in run {} (ids {} to {}): {}\n"
          "Next: check them with 'fdmctl calib show --run {} {}', then fit and activate:\n"
          "  fdmctl calib fit {} --profile {}\n",
          rec->measurements, build.machine, build.run, rec->first_id.value_or(0),
          rec->last_id.value_or(0), rec->message, build.run, db, db, program.header.profile);
      return Status::Ok();
    }
    if (rec) fmt::print("{}\n", rec->message);
  }
  if (!build.wait && build.record) {
    fmt::print(
        "fdmd records the measurements the machine's road gauge reports of the block in run {} "
        "once it is built (the machine's \"calibration\" in 'fdmctl status --json' says when; "
        "'fdmctl calib show --run {} {}' shows them). A machine without a gauge reports none; "
        "then:\n",
        build.run, build.run, db);
  }
  fmt::print(
      "Next: measure the width of every road of the block and record them:\n"
      "  fdmctl calib sheet {} {} --out sheet.csv       (a blank sheet, one row a road)\n"
      "  fdmctl calib measure {} {} --file sheet.csv    (once its widths are filled in)\n"
      "or one road at a time:\n"
      "  fdmctl calib measure {} {} --thickness 0.005in --flow 1.3mm3/s --width 0.0142in\n"
      "then fit and activate: fdmctl calib fit {} --profile {}\n",
      build.run, db, build.run, db, build.run, db, db, program.header.profile);
  return Status::Ok();
}

}  // namespace fdm::cli
