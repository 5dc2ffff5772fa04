// Where fdmd keeps each job's files in its state directory, beside the job store: the machine
// program a job was sliced into, and the stream plan of its build (stream_plan.h). Both are
// named by the job's id, never by anything a user gave.
//
// Thread-safety: pure functions.
#pragma once

#include <string>

#include "fdm/jobstore/job_record.h"

namespace fdm::fdmd {

inline std::string ProgramsDirectory(const std::string& state_directory) {
  return state_directory + "/programs";
}
inline std::string ProgramPath(const std::string& state_directory, jobstore::JobId id) {
  return ProgramsDirectory(state_directory) + "/" + std::to_string(id) + ".fdmprog";
}
inline std::string StreamPlanPath(const std::string& state_directory, jobstore::JobId id) {
  return ProgramsDirectory(state_directory) + "/" + std::to_string(id) + ".stream";
}

}  // namespace fdm::fdmd
