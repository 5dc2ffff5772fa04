// fdmctl calib build: a run's calibration block built on a machine through fdmd. The program is
// the one `fdmctl calib program` writes (fdm/pipeline/calibration_block_program.h); it is uploaded,
// run by drive's program operation and followed to its end (drive_client.h). fdmd records the road
// measurements the machine reports (a road gauge, protocol 1.2) in the run; the operator is told
// how many, or, when the machine reports none, the next step: measure the block's roads and
// record them with `fdmctl calib measure`. fdmctl itself writes nothing to the database.
//
// Thread-safety: one call at a time (it owns SIGINT while it follows the build).
#pragma once

#include <cstdint>
#include <string>

#include "fdm/common/status.h"
#include "fdm/hwlink/program_file.h"

namespace fdm::cli {

struct CalibrationBuild {
  int64_t run = 0;
  std::string db_path;  // named in the next step's commands
  std::string machine;
  std::string socket;  // fdmd's API socket
  bool wait = true;    // follow the build to its end
  bool record = true;  // fdmd records the machine's measurements in the run
};

// Builds `program`, the block of `build.run`, on `build.machine`; prints what was done and the
// next step. The errors of DriveClient (fdmd not running, the machine busy, a fault).
Status BuildCalibrationBlock(const hwlink::ProgramFile& program, const CalibrationBuild& build);

}  // namespace fdm::cli
