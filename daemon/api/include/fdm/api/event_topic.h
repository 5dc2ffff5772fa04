// EventTopic: the live events one server-sent-event stream carries. The daemon publishes from any
// thread; each subscriber (one per connected client) has a bounded queue of its own, so
// publishing never waits for a client: a subscriber whose queue is full when an event comes is
// marked overflowed, its queue is emptied, and the server drops that client (which reconnects and
// sees from the event ids what it missed). Events are numbered from 1 in publishing order.
//
// Thread-safety: every member of EventTopic and Subscription may be called from any thread.
// A subscriber's wake callback runs on the publishing thread, with no lock held: it must only
// schedule work (post to the connection's executor), never block or publish.
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "fdm/common/thread_annotations.h"

namespace fdm::api {

struct Event {
  uint64_t id = 0;
  std::string type;  // the SSE "event:" field; one line
  std::string data;  // any text; each of its lines becomes a "data:" line
};

// The event in text/event-stream form: "id: 7\nevent: job\ndata: {...}\n\n".
std::string FormatSseEvent(const Event& event);

class EventTopic {
 public:
  class Subscription;

  // `queue_limit`: the events a subscriber may have waiting. REQUIRES: queue_limit > 0.
  explicit EventTopic(size_t queue_limit = 256);
  EventTopic(const EventTopic&) = delete;
  EventTopic& operator=(const EventTopic&) = delete;

  // Numbers the event and queues it for every subscriber; returns its id. CR and LF in `type`
  // become spaces (the field is one line).
  uint64_t Publish(std::string_view type, std::string data) EXCLUDES(mu_);

  // A new subscriber that receives the events published from now on. `wake` is called after an
  // event is queued for it or it overflowed. The subscription leaves the topic when destroyed.
  std::shared_ptr<Subscription> Subscribe(std::function<void()> wake) EXCLUDES(mu_);

  size_t subscribers() const EXCLUDES(mu_);
  uint64_t last_id() const EXCLUDES(mu_);

 private:
  mutable Mutex mu_;
  uint64_t next_id_ GUARDED_BY(mu_) = 1;
  std::vector<std::weak_ptr<Subscription>> subscribers_ GUARDED_BY(mu_);
  const size_t queue_limit_;
};

class EventTopic::Subscription {
 public:
  Subscription(std::function<void()> wake, size_t queue_limit);
  Subscription(const Subscription&) = delete;
  Subscription& operator=(const Subscription&) = delete;

  // The events waiting, oldest first (empty once overflowed).
  std::vector<Event> Take() EXCLUDES(mu_);
  // True once an event found the queue full; stays true.
  bool overflowed() const EXCLUDES(mu_);

 private:
  friend class EventTopic;
  // Queues `event`; false when the queue was full (then it is overflowed).
  bool Push(const Event& event) EXCLUDES(mu_);
  void Wake() const {
    if (wake_) wake_();
  }

  const std::function<void()> wake_;
  const size_t queue_limit_;
  mutable Mutex mu_;
  std::deque<Event> queue_ GUARDED_BY(mu_);
  bool overflowed_ GUARDED_BY(mu_) = false;
};

}  // namespace fdm::api
