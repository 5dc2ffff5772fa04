// G-code from a machine program, for viewers and for printers that speak Marlin: millimetres
// (G21), absolute X, Y and Z (G90), relative E (M83). E is the filament a road's volume needs,
// volume / (pi d^2 / 4) for filament diameter d, and the volume is the program's own (flow x
// length / head speed per ROAD command), so the G-code lays what the program lays.
//
// Comments that common viewers understand: ";LAYER_CHANGE", ";Z:", ";HEIGHT:" (PrusaSlicer),
// ";LAYER:" (Cura), ";TYPE:" and ";WIDTH:". At a z step where several thicknesses are laid, the
// nozzle stays at the step's height and each group starts with its own ";HEIGHT:"; each road
// keeps its own flow (its E per millimetre). There is no timestamp: the same program gives the
// same text.
//
// Thread-safety: pure.
#pragma once

#include <span>
#include <string>

#include "fdm/hwlink/commands.h"
#include "fdm/pipeline/build_profile.h"
#include "fdm/roads/road.h"

namespace fdm::pipeline {

// `kinds[i]` names the kind of road command i lays (for ";TYPE:"); it may be empty.
// REQUIRES: head_speed_mm_s > 0; kinds empty or as long as commands.
std::string GcodeFromProgram(std::span<const hwlink::Command> commands,
                             std::span<const roads::RoadKind> kinds, const BuildProfile& profile,
                             double head_speed_mm_s, std::string_view title);

}  // namespace fdm::pipeline
