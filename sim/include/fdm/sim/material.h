// The material: how fast the head moves for a ROAD, and how wide the road it lays comes out.
//
// Head speed. A machine moves roads at its set head speed (MachineModel::road_speed_mm_s); when
// that is 0 (G-code replay) it derives it: a ROAD carries its width w and flow Q, and the layer
// thickness h is the last Z_STEP's.
// The project's roads are stadiums (calibdb/defaults.h, roads/road.h): a road's cross-section is
// its pitch times its thickness, A = h (w - (1 - pi/4) h), so the head speed that carries Q is
//   v = Q / A = Q / (h (w - (1 - pi/4) h)),
// which gives back the profile's head speed for every road the default tables plan.
//
// Laid width. The volume balance Q = v A(w, h) bent by the hidden coefficients and the
// temperatures of MaterialModel (machine_model.h has the formula):
//   w = (Q / (h v)) (k0 + k1 h) f_liq f_ch + c1 h.
//
// Thread-safety: pure functions.
#pragma once

#include "fdm/sim/machine_model.h"

namespace fdm::sim {

// 1 - pi/4: the part of a square h x h a stadium road's rounded sides leave out.
inline constexpr double kStadiumSides = 0.21460183660255172;

// The stadium cross-section of a road of `width_mm` at `thickness_mm`, mm^2; 0 or less when the
// width is too small for the thickness.
double StadiumAreaMm2(double width_mm, double thickness_mm);

// The head speed of a ROAD, mm/s (above). 0 when the cross-section is not positive.
double RoadHeadSpeedMmS(double flow_mm3_s, double width_mm, double thickness_mm);

// The width a road of flow `flow_mm3_s` at head speed `speed_mm_s` comes out at, mm, at the
// given liquefier and chamber temperatures. REQUIRES: thickness and speed > 0.
double LaidWidthMm(const MaterialModel& material, double flow_mm3_s, double thickness_mm,
                   double speed_mm_s, double liquefier_c, double chamber_c);

}  // namespace fdm::sim
