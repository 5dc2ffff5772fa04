// The flags that describe a build job, shared by the commands that run the pipeline: the parts'
// units and placement, the slicing parameters, the method. Every length carries its unit.
#pragma once

#include <string>
#include <vector>

#include "args.h"
#include "fdm/common/result.h"
#include "fdm/mesh/vec3.h"
#include "fdm/slicer/slicing_parameters.h"

namespace fdm::cli {

// --method, --units, --place, --gap, --l-max, --l-min, --c-max, --thicknesses, --proximity,
// --virtual-tolerance, --uniform-thickness, --section-y, --repair.
std::vector<FlagSpec> BuildJobFlags();

// The length of --`flag` into `out`, if given. InvalidArgument naming the flag.
Status LengthFlag(const Args& args, const std::string& flag, Length& out);

std::vector<std::string> SplitCommas(const std::string& s);

// The slicing parameters from the flags, validated.
Result<slicer::SlicingParameters> ParametersFrom(const Args& args);

// --method: local, conventional, uniform or all (`fallback` when not given).
Result<std::vector<slicer::SlicingMethod>> MethodsFrom(const Args& args,
                                                       const std::string& fallback);

// Every --place X,Y[,Z], once per part or not at all.
Result<std::vector<mesh::Vec3>> Placements(const Args& args, size_t parts);

}  // namespace fdm::cli
