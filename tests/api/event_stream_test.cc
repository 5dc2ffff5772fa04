#include <atomic>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "../support/fails_with.h"
#include "fdm/api/event_topic.h"
#include "fdm/api/sse_reader.h"

namespace fdm::api {
namespace {

using test_support::FailsWith;

std::vector<SseEvent> ReadAll(std::string_view bytes, size_t piece) {
  std::vector<SseEvent> out;
  SseReader reader;
  for (size_t i = 0; i < bytes.size(); i += piece) {
    Result<bool> r = reader.Feed(bytes.substr(i, piece), [&](const SseEvent& e) {
      out.push_back(e);
      return true;
    });
    EXPECT_TRUE(r.has_value() && *r);
  }
  return out;
}

TEST(FormatSseEvent, SplitsDataIntoLinesAndReadsBack) {
  const Event e{7, "job", "line one\nline two\r\nthree"};
  const std::string text = FormatSseEvent(e);
  EXPECT_EQ(text, "id: 7\nevent: job\ndata: line one\ndata: line two\ndata: three\n\n");
  for (size_t piece : {1, 3, 1000}) {
    const std::vector<SseEvent> got = ReadAll(": comment\n\n" + text, piece);
    ASSERT_EQ(got.size(), 1u) << piece;
    EXPECT_EQ(got[0].id, "7");
    EXPECT_EQ(got[0].type, "job");
    EXPECT_EQ(got[0].data, "line one\nline two\nthree");
  }
}

TEST(SseReader, AcceptsCrLfAndCrLineEndsAndDefaultsTheType) {
  const std::vector<SseEvent> got = ReadAll("data:a\r\ndata: b\r\r\nid: 2\rdata: c\r\r", 2);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0].data, "a\nb");
  EXPECT_EQ(got[0].type, "message");
  EXPECT_EQ(got[1].id, "2");
  EXPECT_EQ(got[1].data, "c");
}

TEST(SseReader, StopsWhenTheCallbackSaysSoAndBoundsAnEvent) {
  SseReader reader;
  int seen = 0;
  Result<bool> r =
      reader.Feed("data: 1\n\ndata: 2\n\n", [&](const SseEvent&) { return ++seen < 1; });
  ASSERT_TRUE(r.has_value());
  EXPECT_FALSE(*r);
  EXPECT_EQ(seen, 1);
  SseReader small(16);
  EXPECT_TRUE(
      FailsWith(small.Feed("data: " + std::string(32, 'x'), [](const SseEvent&) { return true; }),
                StatusCode::kDataError, "over the limit of 16 bytes"));
}

TEST(EventTopic, NumbersEventsAndQueuesThemPerSubscriber) {
  EventTopic topic(8);
  std::atomic<int> wakes{0};
  auto a = topic.Subscribe([&] { ++wakes; });
  EXPECT_EQ(topic.Publish("t", "one"), 1u);
  auto b = topic.Subscribe({});
  EXPECT_EQ(topic.Publish("t\nx", "two"), 2u);
  const std::vector<Event> got_a = a->Take();
  ASSERT_EQ(got_a.size(), 2u);
  EXPECT_EQ(got_a[1].type, "t x");
  const std::vector<Event> got_b = b->Take();
  ASSERT_EQ(got_b.size(), 1u);
  EXPECT_EQ(got_b[0].id, 2u);
  EXPECT_EQ(wakes.load(), 2);
  EXPECT_EQ(topic.subscribers(), 2u);
  b.reset();
  EXPECT_EQ(topic.subscribers(), 1u);
}

TEST(EventTopic, FullQueueOverflowsThatSubscriberOnly) {
  EventTopic topic(4);
  auto slow = topic.Subscribe({});
  auto fast = topic.Subscribe({});
  for (int i = 0; i < 10; ++i) {
    topic.Publish("n", std::to_string(i));
    EXPECT_EQ(fast->Take().size(), 1u);
  }
  EXPECT_TRUE(slow->overflowed());
  EXPECT_TRUE(slow->Take().empty());
  EXPECT_FALSE(fast->overflowed());
}

TEST(EventTopic, PublishFromManyThreadsKeepsIdsUniqueAndOrdered) {
  EventTopic topic(100000);
  auto sub = topic.Subscribe({});
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&] {
      for (int i = 0; i < 1000; ++i) topic.Publish("n", "x");
    });
  }
  for (auto& t : threads) t.join();
  const std::vector<Event> got = sub->Take();
  ASSERT_EQ(got.size(), 4000u);
  for (size_t i = 0; i < got.size(); ++i) EXPECT_EQ(got[i].id, i + 1);
}

}  // namespace
}  // namespace fdm::api
