// SseReader: the client's parser of server-sent events (text/event-stream), fed bytes in pieces
// of any size. Lines end with LF, CRLF or CR; comments (":...") are skipped, "data" lines are
// joined with "\n", "id" and "event" are kept, other fields are ignored; an event is complete at
// its blank line, and one without data is not delivered (as the HTML standard says).
//
// Thread-safety: none.
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <string_view>

#include "fdm/common/result.h"

namespace fdm::api {

// One server-sent event as the client saw it (comments and heartbeats are not events).
struct SseEvent {
  std::string id;
  std::string type;  // "message" when the server named none
  std::string data;  // data lines joined with "\n"
};

class SseReader {
 public:
  explicit SseReader(size_t max_event_bytes = 1024 * 1024) : max_event_bytes_(max_event_bytes) {}
  // Feeds bytes; calls `on_event` per complete event until it returns false. Returns false when
  // `on_event` did, DataError when one event's lines pass max_event_bytes.
  Result<bool> Feed(std::string_view bytes, const std::function<bool(const SseEvent&)>& on_event);

 private:
  bool Line(std::string_view line, const std::function<bool(const SseEvent&)>& on_event);

  size_t max_event_bytes_;
  std::string line_;
  bool after_cr_ = false;
  SseEvent event_;
  bool has_data_ = false;
  size_t event_bytes_ = 0;
};

}  // namespace fdm::api
