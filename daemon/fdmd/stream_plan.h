// StreamPlan: which of a program's commands a build streams to its machine, in what order, and
// under which of the machine's command indices. A build from the start streams the whole
// program; a build resumed from z step k after the machine lost its state (power, a reset)
// streams the preamble (homing and heating) and then the commands from step k on. Positions in
// the stream are counted from 0; the machine numbers position p as `base + p`.
//
// The plan of a job on a machine is kept beside its program (`programs/JOB.stream`, written
// atomically before the first command of a (re)start is submitted), so that a restarted daemon
// can tell which program command the machine's index stands for.
//
// Thread-safety: a value type.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "fdm/common/result.h"
#include "fdm/hwlink/program_file.h"

namespace fdm::fdmd {

struct StreamPlan {
  struct Piece {
    uint64_t begin = 0;  // program command indices [begin, end)
    uint64_t end = 0;
    friend bool operator==(const Piece&, const Piece&) = default;
  };
  uint64_t base = 0;  // the machine's index of stream position 0
  std::vector<Piece> pieces;

  // The whole program.
  static StreamPlan Whole(const hwlink::ProgramFile& program);
  // The preamble, then the commands from z step `step` on. REQUIRES: step < layers.size().
  static StreamPlan FromStep(const hwlink::ProgramFile& program, size_t step);

  uint64_t size() const;
  // The program command at stream position `position`. REQUIRES: position < size().
  uint64_t ProgramIndex(uint64_t position) const;
  // The stream position of program command `index`, or size() when the plan does not hold it.
  uint64_t PositionOf(uint64_t index) const;

  std::string Encode() const;  // one line of JSON
  // DataError naming what is wrong.
  static Result<StreamPlan> Decode(std::string_view text);
  // The plan of job `job` kept in `state_directory` (programs/JOB.stream), bounded to 64 KiB.
  // The errors of reading the file (NotFound when there is none) and of Decode.
  static Result<StreamPlan> Read(const std::string& state_directory, uint64_t job);
  friend bool operator==(const StreamPlan&, const StreamPlan&) = default;
};

// The z step (0-based) that program command `index` belongs to: the last step whose first
// command is at or before it; 0 for the preamble.
uint32_t ZStepOf(const hwlink::ProgramFile& program, uint64_t index);

// The first z step not completed when the commands below `executed` (program indices) have
// been executed: where a build resumes after the machine lost its state.
size_t FirstIncompleteStep(const hwlink::ProgramFile& program, uint64_t executed);

}  // namespace fdm::fdmd
