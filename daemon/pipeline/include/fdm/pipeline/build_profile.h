// What the pipeline needs to know about the machine and the profile beyond the flow model: names
// for the program's header, temperatures, the road options (width, perimeters, fill style),
// the filament for G-code, and the motion limits the build-time estimate uses.
//
// The calibration database keeps machines, nozzles and profiles (head speed, temperatures, build
// style) but no motion limits; MachineLimits' defaults are stated figures for an FDM 1600-class
// machine, not measurements, and every one of them can be set.
//
// Thread-safety: value types; Validate is pure.
#pragma once

#include <string>

#include "fdm/common/status.h"
#include "fdm/common/units.h"
#include "fdm/roads/road_options.h"

namespace fdm::pipeline {

struct MachineLimits {
  double travel_speed_mm_s = 254.0;        // 10 in/s, moves without deposition
  double xy_acceleration_mm_s2 = 2540.0;   // 100 in/s^2, head moves
  double junction_deviation_mm = 0.02;     // how fast a corner may be taken (see time_estimate.h)
  double z_speed_mm_s = 5.0;               // platform
  double z_acceleration_mm_s2 = 50.0;      // platform
  double z_settle_s = 0.5;                 // after each platform move
  double home_s = 15.0;                    // homing all axes
  double ambient_c = 25.0;                 // heaters start from here
  double liquefier_heating_c_per_s = 2.0;  // warm-up rate of the liquefier
  double chamber_heating_c_per_s = 0.05;   // warm-up rate of the build chamber
};

struct BuildProfile {
  std::string name;         // the calibration profile, e.g. "p400-t12-270-70-raster"
  std::string machine;      // e.g. "fdm1600 (Stratasys FDM 1600)"
  std::string calibration;  // the uid of the fit the flow model holds
  double liquefier_c = 270.0;
  double chamber_c = 70.0;
  Length filament_diameter = Length::In(0.070);  // P400 ABS, for G-code's E axis
  roads::RoadOptions roads;
  MachineLimits limits;
};

// InvalidArgument naming the field, its value and unit, and the allowed range.
Status Validate(const BuildProfile& profile);

}  // namespace fdm::pipeline
