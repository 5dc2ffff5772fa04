// Percent-decoding of request targets (RFC 3986 section 2.1) and the key=value pairs of a query
// string. Decoding never normalises: "%2F", "..", "%00" and every other byte reach the caller
// decoded, and what a name may contain is the handler's decision (see safe_name.h).
//
// Thread-safety: pure functions.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "fdm/common/result.h"

namespace fdm::api {

// kQuery also decodes '+' as a space (HTML form encoding); kPath keeps '+' as it is.
enum class DecodeMode { kPath, kQuery };

// Decodes every "%XX" (hex digits of either case). DataError naming the offset when a '%' is not
// followed by two hex digits.
Result<std::string> PercentDecode(std::string_view text, DecodeMode mode);

// Encodes every byte except the unreserved ones (A-Z a-z 0-9 - . _ ~) as "%XX".
std::string PercentEncode(std::string_view bytes);

// The query's pairs in the order sent, keys and values decoded; a key without '=' has an empty
// value, empty pieces ("a=1&&b=2") are skipped. At most kMaxQueryParams pairs (OutOfRange past
// that); a bad escape is a DataError naming the key.
inline constexpr size_t kMaxQueryParams = 64;
using QueryParams = std::vector<std::pair<std::string, std::string>>;
Result<QueryParams> ParseQuery(std::string_view query);

// A request target split at its first '?' (the fragment, never sent by clients, is not looked
// for). The views point into `target`.
struct TargetParts {
  std::string_view path;
  std::string_view query;  // without the '?'
};
TargetParts SplitTarget(std::string_view target);

}  // namespace fdm::api
