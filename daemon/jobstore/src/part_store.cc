#include "fdm/jobstore/part_store.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

#include <fmt/format.h>

#include "fdm/common/atomic_file.h"
#include "fdm/common/input_file.h"
#include "fdm/hwlink/program_file.h"

namespace fdm::jobstore {
namespace {

// Makes the folder's entries (a rename into it) durable.
Status SyncDirectory(const std::string& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return Status::IoError(fmt::format("{}: cannot open: {}", dir, std::strerror(errno)));
  const int rc = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  if (rc != 0) return Status::IoError(fmt::format("{}: cannot sync: {}", dir, std::strerror(err)));
  return Status::Ok();
}

}  // namespace

Result<PartStore> PartStore::Open(std::string parts_directory, uint64_t max_part_bytes) {
  std::error_code ec;
  std::filesystem::create_directories(parts_directory, ec);
  if (ec || !std::filesystem::is_directory(parts_directory, ec)) {
    return Status::IoError(fmt::format("{}: cannot create the parts folder: {}", parts_directory,
                                       ec ? ec.message() : "not a folder"));
  }
  return PartStore(std::move(parts_directory), max_part_bytes);
}

bool PartStore::IsHash(std::string_view hash) {
  return hash.size() == 16 && hash.find_first_not_of("0123456789abcdef") == std::string_view::npos;
}

std::string PartStore::PathOf(std::string_view hash) const {
  return fmt::format("{}/{}", directory_, hash);
}

Result<StoredPart> PartStore::Put(std::string_view bytes) const {
  if (bytes.empty()) return Status::DataError("a part of 0 bytes holds no mesh");
  if (bytes.size() > max_part_bytes_) {
    return Status::OutOfRange(fmt::format("a part of {} is over the limit of {}",
                                          DescribeByteCount(bytes.size()),
                                          DescribeByteCount(max_part_bytes_)));
  }
  const uint64_t h =
      hwlink::Fnv1a64({reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size()});
  StoredPart part{fmt::format("{:016x}", h), bytes.size()};
  const std::string path = PathOf(part.hash);
  std::error_code ec;
  if (std::filesystem::exists(path, ec)) {
    // Stored files are written whole (atomically), so one that exists is a complete part.
    Result<InputFile> existing = InputFile::Read(path, max_part_bytes_);
    if (existing && existing->bytes() == bytes) return part;  // stored already
    if (existing || existing.error().code() == StatusCode::kOutOfRange) {
      return Status::DataError(fmt::format(
          "part {}: another part with this hash is stored already (an FNV-1a-64 collision); "
          "change a byte of the file (a comment in an ASCII STL) and submit it again",
          part.hash));
    }
    return existing.error().WithContext("reading the stored part");  // never overwritten
  }
  FDM_RETURN_IF_ERROR(WriteFileAtomically(path, bytes));
  FDM_RETURN_IF_ERROR(SyncDirectory(directory_));
  return part;
}

}  // namespace fdm::jobstore
