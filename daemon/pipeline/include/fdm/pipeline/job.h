// A job for the pipeline: the parts and where they go, the slicing methods and parameters, the
// profile and its flow model, and what to produce. fdmctl builds one from its flags, the daemon
// from a request.
//
// Thread-safety: value types.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "fdm/mesh/mesh.h"
#include "fdm/mesh/mesh_loader.h"
#include "fdm/pipeline/build_profile.h"
#include "fdm/slicer/build_layout.h"
#include "fdm/slicer/flow_model.h"
#include "fdm/slicer/slicing_parameters.h"

namespace fdm::pipeline {

// A part: an STL file, or a mesh already in memory (generated parts).
struct JobPart {
  std::string name;                     // for messages, labels and the program's header
  std::string path;                     // the STL file, when `mesh` is empty
  std::optional<mesh::Mesh> mesh;       // in memory
  std::optional<mesh::Vec3> corner_mm;  // where its lowest corner goes; none: in a row
};

struct Job {
  std::vector<JobPart> parts;
  mesh::MeshLoadOptions load;
  slicer::LayoutOptions layout;
  std::vector<slicer::SlicingMethod> methods = {slicer::SlicingMethod::kLocal};
  slicer::SlicingParameters params;
  BuildProfile profile;
  // The profile's calibrated flow model. REQUIRES: not null when `roads`, and outlives the job.
  const slicer::FlowModel* flow = nullptr;
  // Parts placed into each other are refused (DataError naming both and where they overlap)
  // unless this asks for their union, laid once.
  bool allow_overlap = false;
  // false: stop after slicing (each method's plan, no roads or program; `flow` and `profile` are
  // not used, and the parts are read once, without the fingerprint a program needs).
  bool roads = true;
  bool gcode = false;  // also write G-code
  int threads = 0;     // workers for the roads; 0: one per hardware thread, at most 8
};

}  // namespace fdm::pipeline
