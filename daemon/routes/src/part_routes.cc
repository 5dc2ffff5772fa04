// POST /v1/parts: an STL file's bytes as the body, checked and stored by hash.
#include <strings.h>

#include <fmt/format.h>

#include "fdm/common/input_file.h"
#include "json_input.h"
#include "route_context.h"
#include "stl_check.h"

namespace fdm::routes::internal {
namespace {

// The media type of `header` without its parameters and surrounding blanks.
std::string_view MediaType(std::string_view header) {
  header = header.substr(0, header.find(';'));
  while (!header.empty() && (header.front() == ' ' || header.front() == '\t')) {
    header.remove_prefix(1);
  }
  while (!header.empty() && (header.back() == ' ' || header.back() == '\t')) {
    header.remove_suffix(1);
  }
  return header;
}

bool SameText(std::string_view a, std::string_view b) {
  return a.size() == b.size() && ::strncasecmp(a.data(), b.data(), a.size()) == 0;
}

Reply PostPart(const Context& c, const api::Request& request) {
  FDM_RETURN_IF_ERROR(CheckQuery(request, {"name"}));
  const std::optional<std::string_view> name = request.Query("name");
  if (name) FDM_RETURN_IF_ERROR(CheckName(*name, "name"));

  const std::string_view type = MediaType(request.Header("Content-Type").value_or(""));
  if (!SameText(type, "application/octet-stream") && !SameText(type, "model/stl")) {
    return api::Response::Error(
        415, kUnsupportedMediaType,
        fmt::format("a part is uploaded as application/octet-stream or model/stl, not {}",
                    type.empty() ? std::string("without a Content-Type") : Quote(type)));
  }
  const uint64_t limit = c.config().queue.max_parts_bytes;
  if (request.body.size() > limit) {
    return api::Response::Error(
        413, kPayloadTooLarge,
        fmt::format("the part has {}, over the limit of {} (queue.max_parts_mib)",
                    DescribeByteCount(request.body.size()), DescribeByteCount(limit)));
  }
  const std::string label = name ? std::string(*name) : std::string("the upload");
  Result<StlSummary> stl = CheckStl(request.body, label);
  if (!stl) return api::Response::Error(400, kBadStl, stl.error().message());

  Result<jobstore::StoredPart> stored = c.store().StorePart(request.body);
  if (!stored) {
    if (stored.error().code() == StatusCode::kOutOfRange) {
      return api::Response::Error(413, kPayloadTooLarge, stored.error().message());
    }
    return stored.error();
  }
  json out = {{"hash", stored->hash},
              {"bytes", stored->bytes},
              {"facets", stl->facets},
              {"format", mesh::StlFormatName(stl->format)}};
  if (name) out["name"] = *name;
  return api::Response::Json(std::move(out), 201);
}

}  // namespace

Status AddPartRoutes(api::Router& router, const std::shared_ptr<const Context>& context) {
  return Add(router, "POST", "/v1/parts", context, PostPart);
}

}  // namespace fdm::routes::internal
