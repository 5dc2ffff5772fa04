// Writing a job's results to a folder, whole or not at all: everything goes into a temporary
// folder beside the destination, which is renamed into place when complete (atomically replacing
// an existing folder of that name), so a reader never sees a partial output and a failed or
// cancelled job leaves the destination as it was.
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

// IoError naming the path that could not be written (or the destination, when it exists and is
// not a folder); Cancelled, with nothing written, when `control` says so.
Status WriteJobOutput(const JobResult& result, const std::string& dir, const OutputOptions& options,
                      const RunControl& control = {});

}  // namespace fdm::pipeline
