// CalibrationRecorder: the daemon's MeasurementSink. It records a machine's road measurements in
// the configured calibration database (calibdb), opening it for each call (SQLite serialises the
// writers; the API's readers see the run's measurements once the transaction commits).
// A measurement keeps the machine's commanded flow and measured width; its layer thickness is
// the calibration block's layer nearest the machine's (micrometre) report.
//
// Thread-safety: every member may be called from any thread.
#pragma once

#include <string>

#include "measurement_sink.h"

namespace fdm::fdmd {

class CalibrationRecorder final : public MeasurementSink {
 public:
  // `database` empty: none is configured, and every run is refused with a message saying so.
  explicit CalibrationRecorder(std::string database) : database_(std::move(database)) {}

  Status CheckRun(int64_t run) override;
  Result<std::vector<int64_t>> Record(int64_t run, const std::vector<GaugedRoad>& roads,
                                      std::string_view actor, size_t& skipped) override;
  Result<std::string> Keep(int64_t run, const std::vector<GaugedRoad>& roads,
                           const std::string& directory, std::string_view machine) override;

 private:
  std::string database_;
};

}  // namespace fdm::fdmd
