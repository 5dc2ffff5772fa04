// Reading STL files, ASCII and binary, into a TriangleSoup in millimetres.
//
// The format is decided by the content, never by the word "solid" alone: a file is binary when
// its 32-bit facet count matches its size (or when it holds control bytes), ASCII when it starts
// with "solid" and is text. ASCII files may hold several solids, CRLF line ends, upper-case
// keywords and numbers in scientific notation. Stated facet normals are only checked against the
// winding (and counted when they disagree); the winding is what counts.
//
// Errors are Status::DataError with a message that names the file and the line (ASCII) or facet
// and byte offset (binary) and what is wrong; NotFound when the file cannot be opened or read,
// OutOfRange when it is larger than kMeshInputLimitBytes (fdm/common/input_file.h).
// Files are read through InputFile (copied into memory, never mapped), so a file truncated or
// rewritten while it is read gives an error or a consistent read, never a signal. A pipe or a
// device is read in pieces: text starting with "solid" to its end, anything else only as far as
// its binary header's facet count says, so an endless input (/dev/zero) is refused at once.
//
// Thread-safety: the functions are reentrant.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "fdm/common/result.h"
#include "fdm/common/units.h"
#include "fdm/mesh/triangle_soup.h"

namespace fdm::mesh {

enum class StlFormat { kAscii, kBinary };

std::string_view StlFormatName(StlFormat format);  // "ascii" or "binary"

struct StlReadOptions {
  LengthUnit units = LengthUnit::kMillimetre;  // the unit the file's numbers are in
  // A factor every coordinate is multiplied by after the unit (a part too large for the
  // envelope, a model drawn at another scale). REQUIRES: finite and > 0.
  double scale = 1.0;
  // ReadStlFile only: called with every byte read from the file, in order, each exactly once
  // (to fingerprint a file that can be read only once, such as a pipe). Not called by
  // ReadStlBytes, whose caller has the bytes already.
  std::function<void(std::string_view)> observe_bytes;
};

// What the reader saw besides the facets.
struct StlReadInfo {
  StlFormat format = StlFormat::kBinary;
  LengthUnit units = LengthUnit::kMillimetre;  // as read; the soup is always in millimetres
  std::vector<std::string> solid_names;        // ASCII: one per solid; binary: the header's text
  uint64_t file_bytes = 0;
  uint64_t normals_disagreeing = 0;   // stated normal points against the winding's normal
  uint64_t normals_zero = 0;          // stated normal is (0, 0, 0): "compute it yourself"
  uint64_t normals_invalid = 0;       // stated normal is NaN or infinite (ignored)
  std::vector<std::string> warnings;  // tolerated oddities, each naming where it was found
};

struct StlFile {
  TriangleSoup soup;
  StlReadInfo info;
};

// Receives facets one by one as the reader decodes them, so a consumer (the welder) can index
// them without a soup being built first. Corners are in millimetres, in the file's winding.
class FacetSink {
 public:
  virtual ~FacetSink() = default;
  virtual void Reserve(uint64_t facets) { (void)facets; }
  virtual void AddFacet(const Vec3& a, const Vec3& b, const Vec3& c) = 0;
};

// Reads the STL file at `path` into a soup.
Result<StlFile> ReadStlFile(const std::string& path, const StlReadOptions& options = {});

// Reads STL bytes held in memory; `name` stands for the file in messages.
Result<StlFile> ReadStlBytes(std::string_view bytes, std::string_view name,
                             const StlReadOptions& options = {});

// The same, handing each facet to `sink`. On error the sink may have received some facets.
Result<StlReadInfo> ReadStlFile(const std::string& path, const StlReadOptions& options,
                                FacetSink& sink);
Result<StlReadInfo> ReadStlBytes(std::string_view bytes, std::string_view name,
                                 const StlReadOptions& options, FacetSink& sink);

}  // namespace fdm::mesh
