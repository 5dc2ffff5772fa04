#include "output_folder.h"

#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <system_error>

#include "fdm/common/atomic_file.h"

namespace fdm::cli {
namespace {

namespace fs = std::filesystem;

Status IoError(const fs::path& path, const std::string& what, const std::error_code& ec) {
  return Status::IoError(path.string() + ": " + what + ": " + ec.message());
}

Status IoErrno(const fs::path& path, const std::string& what, int err) {
  return IoError(path, what, std::error_code(err, std::generic_category()));
}

// "out/" and "out" name one folder.
fs::path Normalised(const std::string& destination) {
  fs::path p = fs::path(destination).lexically_normal();
  if (!p.has_filename() && p.has_parent_path()) p = p.parent_path();
  return p;
}

std::string PartialPrefix(const fs::path& destination) {
  return "." + destination.filename().string() + ".partial-";
}

// Removes temporary folders that runs which no longer exist left beside `destination` (a run
// killed before it could clean up).
void RemoveAbandonedPartials(const fs::path& destination) {
  std::error_code ec;
  const fs::path parent = destination.parent_path().empty() ? "." : destination.parent_path();
  const std::string prefix = PartialPrefix(destination);
  for (const fs::directory_entry& e : fs::directory_iterator(parent, ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind(prefix, 0) != 0) continue;
    const std::string pid_text = name.substr(prefix.size());
    char* end = nullptr;
    const long pid = std::strtol(pid_text.c_str(), &end, 10);
    if (pid_text.empty() || *end != '\0' || pid <= 0) continue;
    if (::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH) fs::remove_all(e.path(), ec);
  }
}

Status SyncFolder(const fs::path& folder) {
  int fd = ::open(folder.empty() ? "." : folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return IoErrno(folder, "cannot open the folder", errno);
  int err = ::fsync(fd) == 0 ? 0 : errno;
  ::close(fd);
  return err == 0 ? Status::Ok() : IoErrno(folder, "cannot flush the folder", err);
}

}  // namespace

Result<OutputFolder> OutputFolder::Begin(const std::string& destination) {
  const fs::path dest = Normalised(destination);
  if (dest.empty() || dest.filename() == "." || dest.filename() == "..") {
    return Status::InvalidArgument("'" + destination +
                                   "' does not name a folder of its own (the output folder is "
                                   "replaced whole)");
  }
  std::error_code ec;
  const fs::file_status st = fs::symlink_status(dest, ec);
  if (fs::exists(st)) {
    if (!fs::is_directory(st)) {
      return Status::InvalidArgument(dest.string() + ": exists and is not a folder");
    }
    const bool empty = fs::is_empty(dest, ec);
    if (ec) return IoError(dest, "cannot list the folder", ec);
    if (!empty && !fs::exists(dest / kOutputMarker, ec)) {
      return Status::InvalidArgument(
          dest.string() +
          ": the folder holds files that no earlier run wrote; since a run replaces its output "
          "folder whole, give a new or an empty folder");
    }
  }
  const fs::path parent = dest.parent_path();
  if (!parent.empty()) {
    fs::create_directories(parent, ec);
    if (ec) return IoError(dest, "cannot create the folder it goes in, " + parent.string(), ec);
  }
  RemoveAbandonedPartials(dest);
  const fs::path temporary = (parent.empty() ? fs::path(".") : parent) /
                             (PartialPrefix(dest) + std::to_string(::getpid()));
  fs::remove_all(temporary, ec);
  if (!fs::create_directory(temporary, ec)) {
    return IoError(temporary, "cannot create the temporary output folder", ec);
  }
  OutputFolder folder(dest.string(), temporary.string());
  FDM_RETURN_IF_ERROR(WriteFileAtomically(
      (temporary / kOutputMarker).string(),
      "Written by fdmctl. The next run with this output folder replaces the folder whole.\n"));
  return folder;
}

OutputFolder::OutputFolder(OutputFolder&& other) noexcept
    : destination_(std::move(other.destination_)),
      temporary_(std::move(other.temporary_)),
      committed_(other.committed_) {
  other.committed_ = true;  // the moved-from object owns nothing
}

OutputFolder::~OutputFolder() {
  if (committed_) return;
  std::error_code ec;
  fs::remove_all(temporary_, ec);
}

Status OutputFolder::Commit() {
  const fs::path dest = destination_, temporary = temporary_;
  FDM_RETURN_IF_ERROR(SyncFolder(temporary));
  std::error_code ec;
  fs::path previous;  // where the previous output ends up, to be removed
  if (!fs::exists(fs::symlink_status(dest, ec))) {
    fs::rename(temporary, dest, ec);
    if (ec) return IoError(dest, "cannot move the output folder into place", ec);
  } else if (::renameat2(AT_FDCWD, temporary.c_str(), AT_FDCWD, dest.c_str(), RENAME_EXCHANGE) ==
             0) {
    previous = temporary;
  } else if (errno == EINVAL || errno == ENOSYS) {
    // No RENAME_EXCHANGE on this file system: move the old folder aside, then the new one in.
    previous = temporary.string() + ".old";
    fs::rename(dest, previous, ec);
    if (ec) return IoError(dest, "cannot move the previous output folder aside", ec);
    fs::rename(temporary, dest, ec);
    if (ec) {
      std::error_code restore;
      fs::rename(previous, dest, restore);
      return IoError(dest, "cannot move the output folder into place", ec);
    }
  } else {
    return IoErrno(dest, "cannot exchange the output folder with the previous one", errno);
  }
  committed_ = true;
  if (!previous.empty()) {
    fs::remove_all(previous, ec);
    if (ec) return IoError(previous, "cannot remove the previous output folder", ec);
  }
  return SyncFolder(dest.parent_path());
}

}  // namespace fdm::cli
