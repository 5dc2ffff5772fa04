// A folder of output that a run writes whole or not at all (fdmctl slice --out DIR).
//
// The files go into a temporary folder beside the destination (".DIR.partial-PID", on the same
// file system); Commit() puts it in place: a new destination by rename, an existing one by
// exchanging the two atomically (renameat2 RENAME_EXCHANGE; two renames where the file system
// lacks it) and then removing the old. Until Commit() the old folder is untouched; a run that
// fails, or an OutputFolder destroyed without Commit(), removes the temporary folder, so the
// destination holds the previous run's complete output or the new run's, never a mix, and no
// stale file of an earlier run survives a rerun.
//
// Because the destination is replaced whole, it must be a new path, an empty folder, or a folder
// that an earlier run wrote (it holds the marker file kOutputMarker); any other folder is refused
// (InvalidArgument), so that "--out ~" can never delete a home directory. IoError names the path
// that could not be created, renamed or removed.
//
// Thread-safety: one OutputFolder per thread; two runs writing one destination at once each
// produce a whole folder, and the later Commit() wins.
#pragma once

#include <string>

#include "fdm/common/result.h"

namespace fdm::cli {

// Marks a folder as written by a run, so a later run may replace it.
inline constexpr const char* kOutputMarker = ".fdmctl-output";

class OutputFolder {
 public:
  // Checks `destination` (see above), creates its parent folders if missing and the temporary
  // folder beside it, with the marker in it.
  static Result<OutputFolder> Begin(const std::string& destination);

  OutputFolder(OutputFolder&& other) noexcept;
  OutputFolder& operator=(OutputFolder&&) = delete;
  OutputFolder(const OutputFolder&) = delete;
  OutputFolder& operator=(const OutputFolder&) = delete;
  ~OutputFolder();  // removes the temporary folder unless committed

  // Where the run writes its files now: the temporary folder.
  const std::string& path() const { return temporary_; }
  const std::string& destination() const { return destination_; }

  // Puts the temporary folder in place of the destination. REQUIRES: not committed yet.
  Status Commit();

 private:
  OutputFolder(std::string destination, std::string temporary)
      : destination_(std::move(destination)), temporary_(std::move(temporary)) {}

  std::string destination_;
  std::string temporary_;
  bool committed_ = false;
};

}  // namespace fdm::cli
