// POST /v1/programs: a machine program file's bytes as the body, validated whole (CRC, header,
// layer index, every command) and stored by hash for `drive`.
#include <algorithm>
#include <filesystem>
#include <span>

#include <fmt/format.h>

#include "fdm/common/input_file.h"
#include "fdm/hwlink/program_file.h"
#include "fdm/jobstore/part_store.h"
#include "json_input.h"
#include "program_uploads.h"

namespace fdm::routes::internal {

std::string ProgramUploadsDirectory(const std::string& state_directory) {
  return state_directory + "/programs/uploads";
}

Result<std::string> UploadedProgramPath(const std::string& state_directory, std::string_view hash,
                                        std::string_view what) {
  if (!jobstore::PartStore::IsHash(hash)) {
    return Status::InvalidArgument(fmt::format(
        "{}: {} is not a program hash (16 lowercase hex digits, as POST /v1/programs answers)",
        what, Quote(hash)));
  }
  const std::string path = fmt::format("{}/{}", ProgramUploadsDirectory(state_directory), hash);
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    return Status::NotFound(
        fmt::format("{}: no program {} was uploaded (POST /v1/programs)", what, Quote(hash)));
  }
  return path;
}

namespace {

// Removes uploaded programs not uploaded again for kUploadRetention, and the oldest beyond
// kMaxUploads, but never `keep` (the one just uploaded, whose time is renewed).
void PruneUploads(const std::string& directory, const std::string& keep) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_time_type now = fs::file_time_type::clock::now();
  fs::last_write_time(fs::path(directory) / keep, now, ec);
  std::vector<std::pair<fs::file_time_type, fs::path>> uploads;
  for (fs::directory_iterator it(directory, ec), end; !ec && it != end; it.increment(ec)) {
    if (!jobstore::PartStore::IsHash(it->path().filename().string())) continue;
    if (it->path().filename() == keep) continue;
    const fs::file_time_type at = fs::last_write_time(it->path(), ec);
    if (!ec) uploads.emplace_back(at, it->path());
  }
  std::sort(uploads.begin(), uploads.end());  // oldest first
  size_t left = uploads.size();
  for (const auto& [at, path] : uploads) {
    if (now - at < kUploadRetention && left < kMaxUploads) break;
    fs::remove(path, ec);
    --left;
  }
}

Reply PostProgram(const Context& c, const api::Request& request) {
  FDM_RETURN_IF_ERROR(CheckQuery(request, {}));
  const std::span<const uint8_t> bytes(reinterpret_cast<const uint8_t*>(request.body.data()),
                                       request.body.size());
  Result<hwlink::ProgramFile> program = hwlink::DecodeProgramFile(bytes);
  if (!program) {
    return api::Response::Error(
        400, kBadProgram,
        fmt::format("the upload is not a valid program file ({}): {}",
                    DescribeByteCount(bytes.size()), program.error().message()));
  }
  // The server's body limit bounds the upload; the store's own bound is its size, so a stored
  // file under the same hash with more bytes is told apart as a collision too.
  FDM_ASSIGN_OR_RETURN(
      const jobstore::PartStore uploads,
      jobstore::PartStore::Open(ProgramUploadsDirectory(c.config().state_directory),
                                request.body.size()));
  Result<jobstore::StoredPart> stored = uploads.Put(request.body);
  if (!stored) {
    if (stored.error().code() == StatusCode::kDataError) {
      return Status::FailedPrecondition(fmt::format(
          "another program with the hash {:016x} is stored already (an FNV-1a-64 collision); "
          "plan it again with any change and upload that",
          hwlink::Fnv1a64(bytes)));
    }
    return stored.error();
  }
  PruneUploads(ProgramUploadsDirectory(c.config().state_directory), stored->hash);
  return api::Response::Json(
      {{"program", stored->hash},
       {"bytes", stored->bytes},
       {"commands", program->command_count},
       {"z_steps", program->layers.size()},
       {"estimated_s", static_cast<double>(program->header.totals.estimated_ms) / 1000.0}},
      201);
}

}  // namespace

Status AddProgramRoutes(api::Router& router, const std::shared_ptr<const Context>& context) {
  return Add(router, "POST", "/v1/programs", context, PostProgram);
}

}  // namespace fdm::routes::internal
