#include "fdm/api/safe_name.h"

namespace fdm::api {

bool IsSafeName(std::string_view name, size_t max_length) {
  if (name.empty() || name.size() > max_length) return false;
  if (name.front() == '.' || name.front() == '-') return false;
  for (const char c : name) {
    const bool ok = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
                    c == '.' || c == '_' || c == '-';
    if (!ok) return false;
  }
  return true;
}

}  // namespace fdm::api
