#include "job_flags.h"

#include <fmt/format.h>

#include <sstream>

namespace fdm::cli {
namespace {

// A default length as the help shows it and the parser reads it back: "0.03in".
std::string Inches(Length l) { return fmt::format("{:g}in", l.in()); }

}  // namespace

std::vector<FlagSpec> BuildJobFlags(const FlagSpec& out) {
  const slicer::SlicingParameters p;
  std::string thicknesses;
  for (Length t : p.thicknesses) thicknesses += (thicknesses.empty() ? "" : ",") + Inches(t);
  return {
      {"method", true, "local, local-split, conventional, uniform or all", "METHOD", "all"},
      out,
      {"units", true, "unit of the numbers in the STL files: mm, cm, m or in", "UNIT", "mm"},
      {"scale", true, "multiply every coordinate by FACTOR after the unit", "FACTOR", "1"},
      {"place", true, "where the next part's lowest corner goes: X,Y[,Z] (once per part)", "XYZ"},
      {"gap", true, "gap between automatically placed parts", "LENGTH",
       Inches(slicer::LayoutOptions{}.gap)},
      {"l-max", true, "thick slab height L_max", "LENGTH", Inches(p.l_max)},
      {"l-min", true, "thinnest layer L_min", "LENGTH", Inches(p.l_min)},
      {"c-max", true, "cusp height tolerance C_max", "LENGTH", Inches(p.c_max)},
      {"thicknesses", true, "calibrated thin layers", "LIST", thicknesses},
      {"proximity", true, "contour matching: proximity tolerance", "LENGTH", Inches(p.proximity)},
      {"virtual-tolerance", true, "contour matching: virtual test tolerance", "LENGTH",
       Inches(p.virtual_tolerance)},
      {"uniform-thickness", true, "layer thickness of the uniform method", "LENGTH",
       Inches(p.uniform_thickness)},
      {"split-band", true, "local-split: width of the exterior band laid at the region's thickness",
       "LENGTH", Inches(p.split_band)},
      {"section-y", true, "y of the side view's section plane (default: middle of the build)",
       "LENGTH"},
      {"repair", false, "close simple holes in the parts before slicing", ""},
      {"allow-overlap", false, "build the union of parts placed into each other (else refused)",
       ""},
  };
}

Status LengthFlag(const Args& args, const std::string& flag, Length& out) {
  auto v = args.Get(flag);
  if (!v) return Status::Ok();
  Result<Length> l = ParseLength(*v);
  if (!l) return l.error().WithContext(args.Source(flag));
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
  FDM_RETURN_IF_ERROR(LengthFlag(args, "split-band", p.split_band));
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

Result<std::vector<slicer::SlicingMethod>> MethodsFrom(const Args& args) {
  const std::string name = args.Get("method").value_or("all");
  if (name == "all") {
    return std::vector<slicer::SlicingMethod>{
        slicer::SlicingMethod::kUniform, slicer::SlicingMethod::kConventional,
        slicer::SlicingMethod::kLocal, slicer::SlicingMethod::kLocalSplit};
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

Result<pipeline::Job> JobFrom(const Args& args) {
  const auto& files = args.positional();
  if (files.empty()) return Status::InvalidArgument("no STL file given (see --help)");
  pipeline::Job job;
  FDM_ASSIGN_OR_RETURN(job.params, ParametersFrom(args));
  FDM_ASSIGN_OR_RETURN(job.methods, MethodsFrom(args));
  Result<LengthUnit> unit = ParseLengthUnit(args.Get("units").value_or("mm"));
  if (!unit) return unit.error().WithContext("--units");
  job.load.stl.units = *unit;
  FDM_ASSIGN_OR_RETURN(job.load.stl.scale, ParseFactor("scale", args.Get("scale").value_or("1")));
  job.load.repair = args.Has("repair");
  FDM_RETURN_IF_ERROR(LengthFlag(args, "gap", job.layout.gap));
  FDM_ASSIGN_OR_RETURN(const std::vector<mesh::Vec3> places, Placements(args, files.size()));
  for (size_t i = 0; i < files.size(); ++i) {
    pipeline::JobPart part{files[i], files[i], std::nullopt, std::nullopt};
    if (!places.empty()) part.corner_mm = places[i];
    job.parts.push_back(std::move(part));
  }
  job.allow_overlap = args.Has("allow-overlap");
  return job;
}

Result<std::optional<double>> SectionYMm(const Args& args) {
  if (!args.Has("section-y")) return std::optional<double>();
  Length y;
  FDM_RETURN_IF_ERROR(LengthFlag(args, "section-y", y));
  return std::optional<double>(y.mm());
}

}  // namespace fdm::cli
