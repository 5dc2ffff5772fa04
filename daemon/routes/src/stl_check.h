// The check every part passes before the job store keeps it: the bytes are a readable STL
// (binary or ASCII, the mesh library's reader and its rules) with at least one facet. Nothing is
// welded or repaired here; slicing does that later, from the stored bytes.
//
// Thread-safety: reentrant.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "fdm/common/input_file.h"
#include "fdm/common/result.h"
#include "fdm/mesh/stl_reader.h"

namespace fdm::routes::internal {

struct StlSummary {
  uint64_t facets = 0;
  mesh::StlFormat format = mesh::StlFormat::kBinary;
};

// DataError naming `name` and the problem (the reader's message: the line, the facet, a
// truncated file) or "holds no facets".
Result<StlSummary> CheckStl(std::string_view bytes, std::string_view name);

// The bytes of the part file at `path` on the server, read with the bound `max_bytes`.
// InvalidArgument unless the path is absolute and free of NUL bytes; NotFound when it does not
// exist or cannot be read, or is not a regular file (a directory, a device such as /dev/zero,
// a pipe: refused from stat before any open, so a FIFO does not hold the caller); OutOfRange
// over the bound.
Result<InputFile> ReadPartFile(const std::string& path, uint64_t max_bytes);

}  // namespace fdm::routes::internal
