// The defaults a new database starts with: the FDM 1600, P400 ABS, the 0.012 in (T12) nozzle
// with the vendor's limits (layers 0.004 to 0.016 in, roads 0.012 to 0.040 in), and the profile
// for 270/70 C at 0.8 in/s, raster. Its flow curves are derived, not measured: the continuous
// model with the stadium road (a rectangle with half-discs at its sides),
//   Q = v (w h - (1 - pi/4) h^2),  i.e. k0 = 1, k1 = 0, c0 = 0, c1 = 1 - pi/4,
// at the calibration block's four thicknesses, each valid from max(0.012 in, h) (a stadium is
// never narrower than tall) to 0.040 in. They are stored with origin "default".
//
// Thread-safety: pure functions.
#pragma once

#include <vector>

#include "fdm/calibdb/records.h"

namespace fdm::calibdb {

inline constexpr char kDefaultProfileName[] = "p400-t12-270-70-raster";
// The default fit's uid is fixed, so exporting one database and importing into another does not
// bring a second copy of the defaults.
inline constexpr char kDefaultFitUid[] = "defaults-p400-t12-270-70-raster-v1";

Machine DefaultMachine();
Material DefaultMaterial();
Nozzle DefaultNozzle();
ProfileSpec DefaultProfileSpec();
ContinuousCoefficients StadiumCoefficients();
// The default curves, thinnest first.
std::vector<FlowCurve> DefaultCurves();

}  // namespace fdm::calibdb
