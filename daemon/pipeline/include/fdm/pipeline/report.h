// The figures of a job, as `fdmctl plan` and the daemon show them: a table per method (z steps,
// roads, deposition length, travel length against the naive order, material volume, estimated
// build time, area-passes), the comparison of the methods as the thesis' Table 3.1 makes it
// (estimated time and area-passes as a percentage of uniform, and the points local saves over
// conventional), the build-time estimate per z step as CSV, and all of it as JSON.
//
// Thread-safety: pure.
#pragma once

#include <optional>
#include <string>

#include "fdm/common/json_writer.h"
#include "fdm/pipeline/pipeline.h"

namespace fdm::pipeline {

// The table, with a line of units under the heading.
std::string ReportTable(const JobResult& result);

// The thesis' comparison; present when the job ran uniform, conventional and local. Time is the
// fabrication time (MethodReport::fabrication_s: the estimate without warming up and homing, which
// all methods share).
struct MethodComparison {
  double time_pct[3] = {};  // uniform, conventional, local, as a percentage of uniform
  double area_pct[3] = {};
  double time_points = 0.0;  // conventional minus local, in points of uniform
  double area_points = 0.0;
  // local-split, when the job ran it too: its percentages of uniform and the points it saves
  // over conventional and over local.
  struct Split {
    double time_pct = 0.0;
    double area_pct = 0.0;
    double time_points_conventional = 0.0;
    double area_points_conventional = 0.0;
    double time_points_local = 0.0;
    double area_points_local = 0.0;
  };
  std::optional<Split> split;
};
std::optional<MethodComparison> CompareMethods(const JobResult& result);

// "step,z_mm,thicknesses_mm,roads,start_s,seconds,platform_s" and one line per machine z step.
std::string StepsCsv(const MethodResult& m);

// Formats seconds as "h:mm:ss".
std::string FormatDuration(double seconds);

// The whole report as one JSON object (lengths in mm, keys say so).
void WriteReportJson(JsonWriter& json, const JobResult& result);

}  // namespace fdm::pipeline
