#include "fdm/pipeline/job_output.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <stdio.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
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

// Moves the finished `tmp` to `dir`, swapping with an existing folder atomically.
Status Publish(const fs::path& tmp, const fs::path& dir) {
  struct stat st {};
  if (::lstat(dir.c_str(), &st) == 0) {
    if (!S_ISDIR(st.st_mode)) {
      return Status::IoError(dir.string() + " exists and is not a folder; it was left as it is");
    }
    if (::renameat2(AT_FDCWD, tmp.c_str(), AT_FDCWD, dir.c_str(), RENAME_EXCHANGE) != 0) {
      return Status::IoError(
          fmt::format("{}: cannot replace it: {}", dir.string(), std::strerror(errno)));
    }
    std::error_code ec;
    fs::remove_all(tmp, ec);  // the old output, now at the temporary name
    return Status::Ok();
  }
  if (::rename(tmp.c_str(), dir.c_str()) != 0) {
    return Status::IoError(
        fmt::format("{}: cannot create it: {}", dir.string(), std::strerror(errno)));
  }
  return Status::Ok();
}

}  // namespace

Status WriteJobOutput(const JobResult& result, const std::string& dir_name,
                      const OutputOptions& options, const RunControl& control) {
  fs::path dir = fs::path(dir_name).lexically_normal();
  if (dir.has_filename() == false) dir = dir.parent_path();
  if (dir.empty() || dir.filename() == "." || dir.filename() == "..") {
    return Status::InvalidArgument("output folder '" + dir_name + "': name a folder");
  }
  static std::atomic<unsigned> counter{0};
  const fs::path tmp = dir.parent_path() / fmt::format(".{}.tmp-{}-{}", dir.filename().string(),
                                                       ::getpid(), counter.fetch_add(1));
  std::error_code ec;
  fs::create_directory(tmp, ec);
  if (ec) return Status::IoError(tmp.string() + ": " + ec.message());
  auto fail = [&](Status s) {
    std::error_code ignored;
    fs::remove_all(tmp, ignored);
    return s;
  };
  const mesh::Box3 box = mesh::Bounds(result.build.mesh.mesh);
  const double section_y = options.section_y_mm.value_or(0.5 * (box.min.y + box.max.y));
  for (const MethodResult& m : result.methods) {
    if (control.cancelled()) return fail(Status::Cancelled("the job was cancelled while writing"));
    if (Status s = WriteMethod(m, tmp, options, section_y, control); !s.ok()) return fail(s);
  }
  JsonWriter json;
  WriteReportJson(json, result);
  std::string text = ReportTable(result);
  for (const std::string& w : result.warnings) text += "warning: " + w + "\n";
  if (Status s = Write(tmp / "report.json", json.str() + "\n"); !s.ok()) return fail(s);
  if (Status s = Write(tmp / "report.txt", text); !s.ok()) return fail(s);
  if (control.cancelled()) return fail(Status::Cancelled("the job was cancelled while writing"));
  if (Status s = Publish(tmp, dir); !s.ok()) return fail(s);
  return Status::Ok();
}

}  // namespace fdm::pipeline
