// Parts stored content-addressed in the state directory's `parts/` folder: the file of a part is
// named by the FNV-1a-64 hash of its bytes (16 hex digits, the same hash the machine program
// records for its source parts), so equal parts are stored once and no name a user gives ever
// becomes a path. A file is written atomically (temporary file, fsync, rename, fsync of the
// folder) before it is returned, so a part the job store records is on disk whole.
//
// Two different contents with one hash (FNV is not collision resistant) are refused as a
// DataError rather than confused: a part whose hash is already stored is compared byte by byte.
//
// Thread-safety: Put is for one thread at a time in a process (its temporary file is named by
// the process); several processes may share the folder.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "fdm/common/result.h"

namespace fdm::jobstore {

struct StoredPart {
  std::string hash;  // 16 lowercase hex digits
  uint64_t bytes = 0;
};

class PartStore {
 public:
  // The folder `parts_directory`, created if missing. IoError when it cannot be.
  static Result<PartStore> Open(std::string parts_directory, uint64_t max_part_bytes);

  // Stores `bytes` (DataError when empty, OutOfRange over the limit).
  Result<StoredPart> Put(std::string_view bytes) const;
  // The file of a stored part. REQUIRES: IsHash(hash).
  std::string PathOf(std::string_view hash) const;
  // Whether `hash` is well formed: 16 lowercase hex digits.
  static bool IsHash(std::string_view hash);

  const std::string& directory() const { return directory_; }
  uint64_t max_part_bytes() const { return max_part_bytes_; }

 private:
  PartStore(std::string directory, uint64_t max_part_bytes)
      : directory_(std::move(directory)), max_part_bytes_(max_part_bytes) {}
  std::string directory_;
  uint64_t max_part_bytes_;
};

}  // namespace fdm::jobstore
