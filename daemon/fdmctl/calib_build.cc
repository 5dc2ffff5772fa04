#include "calib_build.h"

#include <fmt/format.h>

#include "drive_client.h"

namespace fdm::cli {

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
  FDM_RETURN_IF_ERROR(Perform(client, {{"op", "program"}, {"program", uploaded.hash}}, build.wait,
                              options, command));
  const std::string db = fmt::format("--db {}", build.db_path);
  fmt::print(
      "{}{} on {}: {} roads in {} z steps.\n"
      "Next: measure the width of every road of the block and record them:\n"
      "  fdmctl calib sheet {} {} --out sheet.csv       (a blank sheet, one row a road)\n"
      "  fdmctl calib measure {} {} --file sheet.csv    (once its widths are filled in)\n"
      "or one road at a time:\n"
      "  fdmctl calib measure {} {} --thickness 0.005in --flow 1.3mm3/s --width 0.0142in\n"
      "then fit and activate: fdmctl calib fit {} --profile {}\n",
      label, build.wait ? " is built" : " is queued", build.machine, program.header.totals.roads,
      program.layers.size(), build.run, db, build.run, db, build.run, db, db,
      program.header.profile);
  return Status::Ok();
}

}  // namespace fdm::cli
