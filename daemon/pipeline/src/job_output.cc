#include "fdm/pipeline/job_output.h"

#include <fmt/format.h>

#include <filesystem>

#include "fdm/common/atomic_file.h"
#include "fdm/common/json_writer.h"
#include "fdm/pipeline/pictures.h"
#include "fdm/pipeline/report.h"
#include "fdm/slicer/plan_writers.h"

namespace fdm::pipeline {
namespace {

namespace fs = std::filesystem;

Status Write(const fs::path& path, std::string_view bytes) {
  return WriteFileAtomically(path.string(), bytes);
}

Status WriteMethod(const MethodResult& m, const fs::path& dir, const OutputOptions& options,
                   double section_y, const RunControl& control) {
  const std::string stem(slicer::SlicingMethodName(m.report.method));
  FDM_ASSIGN_OR_RETURN(std::vector<uint8_t> program, hwlink::EncodeProgramFile(m.program.program));
  FDM_RETURN_IF_ERROR(Write(dir / (stem + ".fdmprog"),
                            {reinterpret_cast<const char*>(program.data()), program.size()}));
  if (options.gcode) FDM_RETURN_IF_ERROR(Write(dir / (stem + ".gcode"), m.gcode));
  FDM_RETURN_IF_ERROR(Write(dir / (stem + ".side.svg"), slicer::SideViewSvg(m.plan, section_y)));
  FDM_RETURN_IF_ERROR(Write(dir / (stem + ".steps.csv"), StepsCsv(m)));
  if (!options.layer_pictures) return Status::Ok();
  const fs::path pictures = dir / (stem + ".roads");
  std::error_code ec;
  fs::create_directory(pictures, ec);
  if (ec) return Status::IoError(pictures.string() + ": " + ec.message());
  for (size_t i = 0; i < m.steps.size(); ++i) {
    if (control.cancelled()) return Status::Cancelled("the job was cancelled while writing");
    FDM_RETURN_IF_ERROR(Write(pictures / fmt::format("{:05}.svg", i), RoadsSvg(m, i)));
    control.Report("write " + stem, static_cast<double>(i + 1) / m.steps.size());
  }
  return Status::Ok();
}

}  // namespace

Status WriteJobOutput(const JobResult& result, const std::string& dir_name,
                      const OutputOptions& options, const RunControl& control) {
  const fs::path dir(dir_name);
  const mesh::Box3 box = mesh::Bounds(result.build.mesh.mesh);
  const double section_y = options.section_y_mm.value_or(0.5 * (box.min.y + box.max.y));
  for (const MethodResult& m : result.methods) {
    if (control.cancelled()) return Status::Cancelled("the job was cancelled while writing");
    FDM_RETURN_IF_ERROR(WriteMethod(m, dir, options, section_y, control));
  }
  JsonWriter json;
  WriteReportJson(json, result);
  std::string text = ReportTable(result);
  for (const std::string& w : result.warnings) text += "warning: " + w + "\n";
  FDM_RETURN_IF_ERROR(Write(dir / "report.json", json.str() + "\n"));
  FDM_RETURN_IF_ERROR(Write(dir / "report.txt", text));
  if (control.cancelled()) return Status::Cancelled("the job was cancelled while writing");
  return Status::Ok();
}

}  // namespace fdm::pipeline
