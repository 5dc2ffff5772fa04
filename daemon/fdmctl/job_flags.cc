#include "job_flags.h"

#include <sstream>

namespace fdm::cli {

std::vector<FlagSpec> BuildJobFlags() {
  return {
      {"method", true, "local, conventional, uniform or all (default all)", "METHOD"},
      {"units", true, "unit of the numbers in the STL files: mm (default) or in", "UNIT"},
      {"place", true, "where the next part's lowest corner goes: X,Y[,Z] (once per part)", "XYZ"},
      {"gap", true, "gap between automatically placed parts (default 0.25in)", "LENGTH"},
      {"l-max", true, "thick slab height L_max (default 0.030in)", "LENGTH"},
      {"l-min", true, "thinnest layer L_min (default 0.005in)", "LENGTH"},
      {"c-max", true, "cusp height tolerance C_max (default 0.00354in)", "LENGTH"},
      {"thicknesses", true, "calibrated thin layers (default 0.005in,0.0075in,0.015in)", "LIST"},
      {"proximity", true, "contour matching: proximity tolerance (default 1.0in)", "LENGTH"},
      {"virtual-tolerance", true, "contour matching: virtual test tolerance (default 0in)",
       "LENGTH"},
      {"uniform-thickness", true, "layer thickness of the uniform method (default 0.005in)",
       "LENGTH"},
      {"section-y", true, "y of the side view's section plane (default: middle of the build)",
       "LENGTH"},
      {"repair", false, "close simple holes in the parts before slicing", ""},
  };
}

Status LengthFlag(const Args& args, const std::string& flag, Length& out) {
  auto v = args.Get(flag);
  if (!v) return Status::Ok();
  Result<Length> l = ParseLength(*v);
  if (!l) return l.error().WithContext("--" + flag);
  out = *l;
  return Status::Ok();
}

std::vector<std::string> SplitCommas(const std::string& s) {
  std::vector<std::string> parts;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, ',')) parts.push_back(item);
  return parts;
}

Result<slicer::SlicingParameters> ParametersFrom(const Args& args) {
  slicer::SlicingParameters p;
  FDM_RETURN_IF_ERROR(LengthFlag(args, "l-max", p.l_max));
  FDM_RETURN_IF_ERROR(LengthFlag(args, "l-min", p.l_min));
  FDM_RETURN_IF_ERROR(LengthFlag(args, "c-max", p.c_max));
  FDM_RETURN_IF_ERROR(LengthFlag(args, "proximity", p.proximity));
  FDM_RETURN_IF_ERROR(LengthFlag(args, "virtual-tolerance", p.virtual_tolerance));
  FDM_RETURN_IF_ERROR(LengthFlag(args, "uniform-thickness", p.uniform_thickness));
  if (auto list = args.Get("thicknesses")) {
    p.thicknesses.clear();
    for (const std::string& item : SplitCommas(*list)) {
      Result<Length> l = ParseLength(item);
      if (!l) return l.error().WithContext("--thicknesses");
      p.thicknesses.push_back(*l);
    }
  }
  FDM_RETURN_IF_ERROR(slicer::Validate(p));
  return p;
}

Result<std::vector<slicer::SlicingMethod>> MethodsFrom(const Args& args,
                                                       const std::string& fallback) {
  const std::string name = args.Get("method").value_or(fallback);
  if (name == "all") {
    return std::vector<slicer::SlicingMethod>{slicer::SlicingMethod::kUniform,
                                              slicer::SlicingMethod::kConventional,
                                              slicer::SlicingMethod::kLocal};
  }
  Result<slicer::SlicingMethod> m = slicer::ParseSlicingMethod(name);
  if (!m) return m.error().WithContext("--method");
  return std::vector<slicer::SlicingMethod>{*m};
}

Result<std::vector<mesh::Vec3>> Placements(const Args& args, size_t parts) {
  std::vector<mesh::Vec3> out;
  for (const std::string& place : args.GetAll("place")) {
    std::vector<std::string> xyz = SplitCommas(place);
    if (xyz.size() < 2 || xyz.size() > 3) {
      return Status::InvalidArgument("--place '" + place + "': give X,Y or X,Y,Z");
    }
    double v[3] = {0, 0, 0};
    for (size_t k = 0; k < xyz.size(); ++k) {
      Result<Length> l = ParseLength(xyz[k]);
      if (!l) return l.error().WithContext("--place");
      v[k] = l->mm();
    }
    out.push_back({v[0], v[1], v[2]});
  }
  if (!out.empty() && out.size() != parts) {
    return Status::InvalidArgument("--place was given " + std::to_string(out.size()) +
                                   " times for " + std::to_string(parts) +
                                   " parts: give it once per part, or not at all");
  }
  return out;
}

}  // namespace fdm::cli
