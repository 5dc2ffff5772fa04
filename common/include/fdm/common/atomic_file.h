// Writing whole files so that a crash or a full disk never leaves a partial file under the final
// name: the bytes go to a temporary file beside it, are flushed to disk, then renamed into place.
#pragma once

#include <string>
#include <string_view>

#include "fdm/common/status.h"

namespace fdm {

// Replaces `path` with `contents`. IoError names the path and the system's reason.
Status WriteFileAtomically(const std::string& path, std::string_view contents);

}  // namespace fdm
