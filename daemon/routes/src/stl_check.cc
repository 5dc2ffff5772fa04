#include "stl_check.h"

#include <sys/stat.h>

#include <cerrno>
#include <cstring>

#include <fmt/format.h>

namespace fdm::routes::internal {
namespace {

// Counts facets: the reader decodes every one, nothing is kept.
class FacetCounter : public mesh::FacetSink {
 public:
  void AddFacet(const mesh::Vec3&, const mesh::Vec3&, const mesh::Vec3&) override { ++facets; }
  uint64_t facets = 0;
};

}  // namespace

Result<StlSummary> CheckStl(std::string_view bytes, std::string_view name) {
  if (bytes.empty()) return Status::DataError(fmt::format("{}: the STL is empty (0 bytes)", name));
  FacetCounter counter;
  FDM_ASSIGN_OR_RETURN(const mesh::StlReadInfo info,
                       mesh::ReadStlBytes(bytes, name, mesh::StlReadOptions{}, counter));
  if (counter.facets == 0) {
    return Status::DataError(
        fmt::format("{}: the {} STL holds no facets", name, mesh::StlFormatName(info.format)));
  }
  return StlSummary{counter.facets, info.format};
}

Result<InputFile> ReadPartFile(const std::string& path, uint64_t max_bytes) {
  if (path.empty() || path[0] != '/') {
    return Status::InvalidArgument(
        fmt::format("'{}' is not an absolute path (the server reads it, from its own root)", path));
  }
  if (path.find('\0') != std::string::npos) {
    return Status::InvalidArgument("the path holds a NUL byte");
  }
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    return Status::NotFound(fmt::format("{}: {}", path, std::strerror(errno)));
  }
  if (S_ISDIR(st.st_mode)) return Status::NotFound(fmt::format("{}: is a folder", path));
  if (!S_ISREG(st.st_mode)) {
    return Status::NotFound(fmt::format(
        "{}: not a regular file (a device, a pipe or a socket): a part must be a file", path));
  }
  if (static_cast<uint64_t>(st.st_size) > max_bytes) {
    return Status::OutOfRange(fmt::format("{}: {} is over the limit of {}", path,
                                          DescribeByteCount(static_cast<uint64_t>(st.st_size)),
                                          DescribeByteCount(max_bytes)));
  }
  return InputFile::Read(path, max_bytes);
}

}  // namespace fdm::routes::internal
