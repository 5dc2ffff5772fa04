// MeasurementSink: where a machine runner hands the road measurements a machine reported while
// it built a calibration run's block (`fdmctl calib build`), so the runner knows nothing of the
// calibration database. CalibrationRecorder (calibration_recorder.h) is the daemon's.
//
// Thread-safety: implementations may be called from any thread.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "fdm/common/result.h"
#include "fdm/hwlink/messages.h"

namespace fdm::fdmd {

// One road the machine measured, with where it lies in the program that laid it.
struct GaugedRoad {
  hwlink::MeasuredRoad road;
  uint32_t z_step = 0;         // 0-based, of the program
  uint64_t program_index = 0;  // the ROAD's index in the program
};

class MeasurementSink {
 public:
  virtual ~MeasurementSink() = default;
  // OK when measurements can be recorded in `run`: NotFound for an unknown run,
  // FailedPrecondition when there is no database to record them in.
  virtual Status CheckRun(int64_t run) = 0;
  // Records `roads` in `run`, all or none, as reported by `actor`; returns the new ids in order
  // and, in `skipped`, how many roads were left out (not of a layer the block has).
  virtual Result<std::vector<int64_t>> Record(int64_t run, const std::vector<GaugedRoad>& roads,
                                              std::string_view actor, size_t& skipped) = 0;
  // Keeps `roads` of `run` that Record could not take as a measurement sheet (the CSV `fdmctl
  // calib measure RUN --file` reads) in `directory`, created if need be; returns the file.
  virtual Result<std::string> Keep(int64_t run, const std::vector<GaugedRoad>& roads,
                                   const std::string& directory, std::string_view machine) = 0;
};

}  // namespace fdm::fdmd
