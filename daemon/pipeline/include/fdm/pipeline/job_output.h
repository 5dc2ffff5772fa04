// Writing a job's results into a folder. The folder is the caller's: to have it whole or absent,
// write into a temporary folder that is put in place once everything is written (fdmctl plan
// writes into its OutputFolder, which also refuses to replace a folder no run wrote).
//
// Per method: <method>.fdmprog (docs/PROGRAM.md), <method>.gcode (when asked), <method>.side.svg
// (the build cut at y, layers coloured by thickness), <method>.roads/NNNNN.svg (one per z step,
// when asked), <method>.steps.csv (the build-time estimate per z step); and report.txt and
// report.json for the whole job.
//
// Thread-safety: one writer per destination.
#pragma once

#include <optional>
#include <string>

#include "fdm/common/status.h"
#include "fdm/pipeline/pipeline.h"
#include "fdm/pipeline/run_control.h"

namespace fdm::pipeline {

struct OutputOptions {
  bool gcode = false;
  bool layer_pictures = true;
  std::optional<double> section_y_mm;  // the side view's plane; none: the build's middle
};

// Writes the files into `dir`. REQUIRES: `dir` is an existing folder. IoError naming the path
// that could not be written; Cancelled when `control` says so (the caller then discards `dir`).
Status WriteJobOutput(const JobResult& result, const std::string& dir, const OutputOptions& options,
                      const RunControl& control = {});

}  // namespace fdm::pipeline
