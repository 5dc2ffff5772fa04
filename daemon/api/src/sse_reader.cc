#include "fdm/api/sse_reader.h"

#include <fmt/format.h>

namespace fdm::api {

Result<bool> SseReader::Feed(std::string_view bytes,
                             const std::function<bool(const SseEvent&)>& on_event) {
  for (const char c : bytes) {
    if (c == '\n' && after_cr_) {  // the LF of a CRLF: the line ended at the CR
      after_cr_ = false;
      continue;
    }
    after_cr_ = c == '\r';
    if (c == '\r' || c == '\n') {
      const bool go_on = Line(line_, on_event);
      line_.clear();
      if (!go_on) return false;
      continue;
    }
    line_.push_back(c);
    if (event_bytes_ + line_.size() > max_event_bytes_) {
      return Status::DataError(
          fmt::format("an event of the stream is over the limit of {} bytes", max_event_bytes_));
    }
  }
  return true;
}

bool SseReader::Line(std::string_view line, const std::function<bool(const SseEvent&)>& on_event) {
  if (line.empty()) {
    SseEvent done = std::move(event_);
    const bool deliver = has_data_;
    event_ = SseEvent{};
    has_data_ = false;
    event_bytes_ = 0;
    if (!deliver) return true;
    if (done.type.empty()) done.type = "message";
    return on_event(done);
  }
  event_bytes_ += line.size();
  if (line.front() == ':') return true;  // a comment
  const size_t colon = line.find(':');
  const std::string_view field = line.substr(0, colon);
  std::string_view value =
      colon == std::string_view::npos ? std::string_view() : line.substr(colon + 1);
  if (!value.empty() && value.front() == ' ') value.remove_prefix(1);
  if (field == "data") {
    if (has_data_) event_.data.push_back('\n');
    event_.data.append(value);
    has_data_ = true;
  } else if (field == "id") {
    event_.id = std::string(value);
  } else if (field == "event") {
    event_.type = std::string(value);
  }
  return true;
}

}  // namespace fdm::api
