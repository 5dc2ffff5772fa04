// Reading input files with a bound. Every reader of user input (STL, calibration CSV and JSON,
// link recordings) goes through here, so the rules are the same everywhere:
//
// - A limit on the bytes read, chosen by the caller and named in the error. An endless source
//   (/dev/zero, a pipe that never closes) fails at the limit instead of growing without bound.
// - Copy on read, never mmap: a mapped file that another program truncates while it is read kills
//   the reader with SIGBUS, and fdmd reads files it does not own. The bytes are read into memory
//   (huge pages for large files, which costs about what pre-faulting a mapping did).
// - A regular file that changes while it is read (its size or modification time moves, or it ends
//   early) is refused with a message saying so: the caller never sees a torn file.
//
// Errors: NotFound when the input does not exist or cannot be opened or read (a directory, no
// permission, an I/O error), OutOfRange when it is larger than the limit, DataError when it
// changed while being read. Every message starts with the path.
//
// Thread-safety: InputFile is a value (move-only); InputStream is for one thread at a time.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include "fdm/common/result.h"

namespace fdm {

// Limits the project's readers use; each reader documents which one applies.
inline constexpr uint64_t kMeshInputLimitBytes = uint64_t{4} << 30;     // 4 GiB: ~80M binary facets
inline constexpr uint64_t kTableInputLimitBytes = uint64_t{64} << 20;   // 64 MiB: CSV and JSON
inline constexpr uint64_t kStreamInputLimitBytes = uint64_t{64} << 30;  // 64 GiB: recordings

// The whole contents of one input file, read once.
class InputFile {
 public:
  // Reads `path` (a regular file, a pipe, a character device, "-" is not special) up to
  // `max_bytes`. See the file comment for the errors.
  static Result<InputFile> Read(const std::string& path, uint64_t max_bytes);

  InputFile(InputFile&&) noexcept;
  InputFile& operator=(InputFile&&) noexcept;
  InputFile(const InputFile&) = delete;
  InputFile& operator=(const InputFile&) = delete;
  ~InputFile();

  std::string_view bytes() const { return {data_, size_}; }

 private:
  InputFile() = default;
  void Release();

  char* data_ = nullptr;
  size_t size_ = 0;
  size_t capacity_ = 0;  // bytes allocated at data_
};

// An input read in pieces, for formats decoded as they stream (link recordings), with the same
// limit, errors and change detection as InputFile. Move-only; closes the file when destroyed.
class InputStream {
 public:
  static Result<InputStream> Open(const std::string& path, uint64_t max_bytes);

  InputStream(InputStream&&) noexcept;
  InputStream& operator=(InputStream&&) noexcept;
  InputStream(const InputStream&) = delete;
  InputStream& operator=(const InputStream&) = delete;
  ~InputStream();

  // Reads up to `buffer.size()` bytes; 0 at the end of the input. OutOfRange once more than the
  // limit would have been read, DataError when a regular file changed under the reader.
  Result<size_t> Read(std::span<char> buffer);
  // Bytes returned so far.
  uint64_t offset() const { return offset_; }
  const std::string& path() const { return path_; }
  // True for a regular file (its size is known at open), false for a pipe or a device.
  bool regular_file() const { return regular_; }
  // A regular file's size when it was opened (0 for a pipe or a device).
  uint64_t size_at_open() const { return static_cast<uint64_t>(size_at_open_); }

 private:
  InputStream() = default;

  int fd_ = -1;
  std::string path_;
  uint64_t max_bytes_ = 0;
  uint64_t offset_ = 0;
  bool regular_ = false;
  int64_t size_at_open_ = 0;
  int64_t mtime_ns_at_open_ = 0;
};

// Formats a byte count for messages: "64 MiB", "4 GiB", "1000 bytes".
std::string DescribeByteCount(uint64_t bytes);

}  // namespace fdm
