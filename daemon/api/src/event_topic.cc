#include "fdm/api/event_topic.h"

#include <algorithm>
#include <cassert>
#include <utility>

#include <fmt/format.h>

namespace fdm::api {

std::string FormatSseEvent(const Event& event) {
  std::string out = fmt::format("id: {}\n", event.id);
  if (!event.type.empty()) fmt::format_to(std::back_inserter(out), "event: {}\n", event.type);
  std::string_view data = event.data;
  // Every line of the data is a "data:" line; "\r\n", "\r" and "\n" all end one.
  while (true) {
    const size_t end = data.find_first_of("\r\n");
    fmt::format_to(std::back_inserter(out), "data: {}\n", data.substr(0, end));
    if (end == std::string_view::npos) break;
    const size_t skip = data[end] == '\r' && end + 1 < data.size() && data[end + 1] == '\n' ? 2 : 1;
    data.remove_prefix(end + skip);
  }
  out.push_back('\n');
  return out;
}

EventTopic::EventTopic(size_t queue_limit) : queue_limit_(queue_limit) { assert(queue_limit > 0); }

uint64_t EventTopic::Publish(std::string_view type, std::string data) {
  Event event;
  event.type = std::string(type);
  std::replace_if(
      event.type.begin(), event.type.end(), [](char c) { return c == '\r' || c == '\n'; }, ' ');
  event.data = std::move(data);
  std::vector<std::shared_ptr<Subscription>> woken;
  {
    MutexLock lock(mu_);
    event.id = next_id_++;
    std::erase_if(subscribers_, [](const std::weak_ptr<Subscription>& w) { return w.expired(); });
    for (const std::weak_ptr<Subscription>& weak : subscribers_) {
      if (std::shared_ptr<Subscription> s = weak.lock()) {
        s->Push(event);
        woken.push_back(std::move(s));
      }
    }
  }
  for (const auto& s : woken) s->Wake();
  return event.id;
}

std::shared_ptr<EventTopic::Subscription> EventTopic::Subscribe(std::function<void()> wake) {
  auto s = std::make_shared<Subscription>(std::move(wake), queue_limit_);
  MutexLock lock(mu_);
  subscribers_.push_back(s);
  return s;
}

size_t EventTopic::subscribers() const {
  MutexLock lock(mu_);
  return static_cast<size_t>(std::count_if(subscribers_.begin(), subscribers_.end(),
                                           [](const auto& w) { return !w.expired(); }));
}

uint64_t EventTopic::last_id() const {
  MutexLock lock(mu_);
  return next_id_ - 1;
}

EventTopic::Subscription::Subscription(std::function<void()> wake, size_t queue_limit)
    : wake_(std::move(wake)), queue_limit_(queue_limit) {}

std::vector<Event> EventTopic::Subscription::Take() {
  MutexLock lock(mu_);
  std::vector<Event> out(std::make_move_iterator(queue_.begin()),
                         std::make_move_iterator(queue_.end()));
  queue_.clear();
  return out;
}

bool EventTopic::Subscription::overflowed() const {
  MutexLock lock(mu_);
  return overflowed_;
}

bool EventTopic::Subscription::Push(const Event& event) {
  MutexLock lock(mu_);
  if (overflowed_) return false;
  if (queue_.size() >= queue_limit_) {
    overflowed_ = true;
    queue_.clear();
    return false;
  }
  queue_.push_back(event);
  return true;
}

}  // namespace fdm::api
