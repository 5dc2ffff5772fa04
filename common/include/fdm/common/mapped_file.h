// MappedFile: a read-only view of a whole file. Regular files are memory-mapped (so a large file
// is never copied); pipes and other non-seekable files are read into memory instead.
// The view stays valid until the MappedFile is destroyed. Move-only.
#pragma once

#include <memory>
#include <string>
#include <string_view>

#include "fdm/common/result.h"

namespace fdm {

class MappedFile {
 public:
  // Opens `path`. NotFound when it does not exist, IoError when it cannot be read.
  static Result<MappedFile> Open(const std::string& path);

  MappedFile(MappedFile&&) noexcept;
  MappedFile& operator=(MappedFile&&) noexcept;
  ~MappedFile();

  std::string_view bytes() const { return bytes_; }

 private:
  MappedFile() = default;
  void Release();

  void* map_ = nullptr;  // mmap'ed region, or nullptr
  size_t map_size_ = 0;
  std::string copy_;  // contents of a file that could not be mapped
  std::string_view bytes_;
};

}  // namespace fdm
