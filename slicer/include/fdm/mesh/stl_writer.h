// Writing a Mesh as STL, binary or ASCII, with normals computed from the winding. Coordinates are
// written in `units` (millimetres by default). Files are written to a temporary name and renamed
// into place, so a crash never leaves a half-written file under the final name.
#pragma once

#include <string>
#include <string_view>

#include "fdm/common/result.h"
#include "fdm/common/units.h"
#include "fdm/mesh/mesh.h"
#include "fdm/mesh/stl_reader.h"

namespace fdm::mesh {

struct StlWriteOptions {
  StlFormat format = StlFormat::kBinary;
  LengthUnit units = LengthUnit::kMillimetre;
  std::string solid_name = "fdmd";  // ASCII solid name, or the binary header's text
};

// The bytes of `mesh` as an STL file.
std::string StlBytes(const Mesh& mesh, const StlWriteOptions& options = {});

// Writes `mesh` to `path` atomically. IoError names the path and the system's reason.
Status WriteStlFile(const std::string& path, const Mesh& mesh, const StlWriteOptions& options = {});

}  // namespace fdm::mesh
