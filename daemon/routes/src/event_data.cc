#include "fdm/routes/event_data.h"

#include <nlohmann/json.hpp>

namespace fdm::routes {

// Text from requests may hold ill-formed UTF-8; `replace` keeps the data valid JSON.
std::string JobEventData(int64_t job, std::string_view state, std::string_view reason,
                         std::string_view actor) {
  return nlohmann::json{{"job", job}, {"state", state}, {"reason", reason}, {"actor", actor}}.dump(
      -1, ' ', false, nlohmann::json::error_handler_t::replace);
}

std::string PlateEventData(std::string_view machine, bool plate_clear, std::string_view actor) {
  return nlohmann::json{{"machine", machine}, {"plate_clear", plate_clear}, {"actor", actor}}.dump(
      -1, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace fdm::routes
