// Rendering a PreparedMesh's report for people (aligned text) and for scripts (JSON). Text shows
// lengths in `units` with the unit written after every number; JSON always uses millimetres and
// says so in each key (bounds_mm, area_mm2, volume_mm3).
#pragma once

#include <string>

#include "fdm/common/json_writer.h"
#include "fdm/common/units.h"
#include "fdm/mesh/mesh_loader.h"

namespace fdm::mesh {

std::string FormatMeshReport(const PreparedMesh& part, LengthUnit units);

void WriteMeshReportJson(const PreparedMesh& part, JsonWriter& json);

}  // namespace fdm::mesh
