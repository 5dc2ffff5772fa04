// Machine programs uploaded for `drive` (POST /v1/programs), stored content-addressed in the
// state directory's `programs/uploads/` folder: a program's file is named by the FNV-1a-64 hash
// of its bytes (16 hex digits), written atomically before its hash is answered, so a hash the API
// gave out names a whole, validated file, and no name from a request becomes a path. The drive
// endpoint (drive_routes.cc) finds a program by that hash. Each upload renews its program's time
// and removes the programs not uploaded again for kUploadRetention (and the oldest beyond
// kMaxUploads); a drive reads its program whole when it starts, so removing one later is safe.
//
// Thread-safety: pure functions over the file system; the handlers that store run on one thread
// (routes.h).
#pragma once

#include <chrono>
#include <memory>
#include <string>
#include <string_view>

#include "fdm/api/router.h"
#include "fdm/common/result.h"
#include "route_context.h"

namespace fdm::routes::internal {

// The code of a program upload that is not a valid program file (its message names the field
// and byte offset, or the CRC values).
inline constexpr std::string_view kBadProgram = "bad_program";
// The code of a drive request naming a program hash that was never uploaded.
inline constexpr std::string_view kUnknownProgram = "unknown_program";

inline constexpr std::chrono::hours kUploadRetention{7 * 24};
inline constexpr size_t kMaxUploads = 256;

// `state_directory`/programs/uploads.
std::string ProgramUploadsDirectory(const std::string& state_directory);

// The file of the uploaded program `hash`. InvalidArgument naming `what` when `hash` is not 16
// lowercase hex digits; NotFound when no such program is stored.
Result<std::string> UploadedProgramPath(const std::string& state_directory, std::string_view hash,
                                        std::string_view what);

// POST /v1/programs (program_routes.cc) and POST /v1/machines/{name}/drive (drive_routes.cc).
Status AddProgramRoutes(api::Router& router, const std::shared_ptr<const Context>& context);
Status AddDriveRoutes(api::Router& router, const std::shared_ptr<const Context>& context);

}  // namespace fdm::routes::internal
