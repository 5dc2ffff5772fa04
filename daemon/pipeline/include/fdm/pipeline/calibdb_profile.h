// A BuildProfile and its flow model from the calibration database (a profile's machine, nozzle,
// temperatures, head speed, build style and active fit), or the built-in defaults a new database
// starts with (calibdb/defaults.h: the FDM 1600, P400 ABS, T12 tip, 270/70 C raster, its derived
// curves) when there is no database. Built only with the calibration database.
//
// Thread-safety: the results are values; the database must be used by one thread at a time.
#pragma once

#include <memory>
#include <string>

#include "fdm/calibdb/database.h"
#include "fdm/calibdb/stored_flow_model.h"
#include "fdm/common/result.h"
#include "fdm/pipeline/build_profile.h"

namespace fdm::pipeline {

struct CalibratedProfile {
  BuildProfile profile;
  std::unique_ptr<calibdb::StoredFlowModel> flow;
  bool built_in = false;  // the defaults, not read from a database
};

// `profile` of the database: NotFound for an unknown profile or one without an active fit.
Result<CalibratedProfile> LoadCalibratedProfile(calibdb::CalibrationDb& db,
                                                const std::string& profile);

// The defaults (calibdb::kDefaultProfileName) without a database.
Result<CalibratedProfile> DefaultCalibratedProfile();

}  // namespace fdm::pipeline
