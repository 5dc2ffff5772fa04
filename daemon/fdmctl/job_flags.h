// The flags that describe a build job, shared by the commands that run the pipeline (slice,
// plan): the parts and their units, scale and placement, the slicing parameters, the method. The
// defaults shown in --help are taken from SlicingParameters and LayoutOptions, so they are the
// ones used. Every length carries its unit; every error is InvalidArgument naming the flag.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "args.h"
#include "fdm/common/result.h"
#include "fdm/mesh/vec3.h"
#include "fdm/pipeline/job.h"
#include "fdm/slicer/slicing_parameters.h"

namespace fdm::cli {

// --method, `out` (the command's own --out), --units, --scale, --place, --gap, --l-max, --l-min,
// --c-max, --thicknesses, --proximity, --virtual-tolerance, --uniform-thickness, --section-y,
// --repair, --allow-overlap, in the order --help lists them.
std::vector<FlagSpec> BuildJobFlags(const FlagSpec& out);

// The length of --`flag` into `out`, if given.
Status LengthFlag(const Args& args, const std::string& flag, Length& out);

std::vector<std::string> SplitCommas(const std::string& s);

// The slicing parameters from the flags, validated.
Result<slicer::SlicingParameters> ParametersFrom(const Args& args);

// --method: local, conventional, uniform or all.
Result<std::vector<slicer::SlicingMethod>> MethodsFrom(const Args& args);

// Every --place X,Y[,Z], once per part or not at all.
Result<std::vector<mesh::Vec3>> Placements(const Args& args, size_t parts);

// The job the flags describe: every positional argument an STL file, with its units, scale,
// repair and place; the layout, parameters, methods and --allow-overlap. The profile, flow model
// and what to produce are the command's to set.
Result<pipeline::Job> JobFrom(const Args& args);

// --section-y in millimetres, if given.
Result<std::optional<double>> SectionYMm(const Args& args);

}  // namespace fdm::cli
