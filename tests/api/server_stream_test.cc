// Event streams (order, heartbeats, a slow client beside a fast one) and graceful stop.
#include <atomic>
#include <future>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "../support/fails_with.h"
#include "../support/value_or_fail.h"
#include "api_test_util.h"
#include "fdm/api/api_client.h"
#include "fdm/api/event_topic.h"

namespace fdm::api {
namespace {

using fdm::testing::TempDir;
using test_support::FailsWith;
using test_support::ValueOrFail;
using testing::Exchange;
using testing::RawConnect;
using testing::ReadFor;
using testing::RunningServer;
using testing::SendAll;

// Waits up to 10 s for `condition`.
template <typename F>
bool Eventually(F condition) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (!condition()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

class StreamTest : public ::testing::Test {
 protected:
  void StartServer(ServerLimits limits = {}, size_t queue_limit = 256) {
    topic_ = std::make_shared<EventTopic>(queue_limit);
    Router router;
    ASSERT_TRUE(router
                    .Add("GET", "/v1/events",
                         [t = topic_](const Request&) { return Response::EventStream(t); })
                    .ok());
    ASSERT_TRUE(router
                    .Add("GET", "/v1/ping",
                         [](const Request&) {
                           return Response::Json({{"pong", true}});
                         })
                    .ok());
    ServerOptions options;
    options.unix_socket.path = dir_.File("api.sock");
    options.limits = limits;
    options.log = [](std::string_view) {};
    server_ = ValueOrFail(RunningServer::Start(std::move(router), options), "start");
  }

  TempDir dir_;
  std::shared_ptr<EventTopic> topic_;
  std::unique_ptr<RunningServer> server_;
};

TEST_F(StreamTest, DeliversEventsInOrder) {
  StartServer();
  std::vector<SseEvent> got;
  std::thread reader([&] {
    ApiClient client = ApiClient::Unix(dir_.File("api.sock"));
    const Status s = client.Stream("/v1/events", [&](const SseEvent& e) {
      got.push_back(e);
      return got.size() < 100;
    });
    EXPECT_TRUE(s.ok()) << s.ToString();
  });
  ASSERT_TRUE(Eventually([&] { return topic_->subscribers() == 1; }));
  std::thread publisher([&] {
    for (int i = 0; i < 100; ++i) {
      topic_->Publish("progress",
                      i % 10 == 0 ? "line\nbreak " + std::to_string(i) : std::to_string(i));
    }
  });
  publisher.join();
  reader.join();
  ASSERT_EQ(got.size(), 100u);
  for (int i = 0; i < 100; ++i) {
    EXPECT_EQ(got[i].id, std::to_string(i + 1));
    EXPECT_EQ(got[i].type, "progress");
    EXPECT_EQ(got[i].data, i % 10 == 0 ? "line\nbreak " + std::to_string(i) : std::to_string(i));
  }
}

TEST_F(StreamTest, SendsHeartbeatsWhileQuiet) {
  ServerLimits limits;
  limits.heartbeat_interval = std::chrono::milliseconds(50);
  StartServer(limits);
  const std::string text =
      Exchange(dir_.File("api.sock"), "GET /v1/events HTTP/1.1\r\nHost: x\r\n\r\n",
               std::chrono::seconds(5), ": heartbeat\n\n: heartbeat\n\n");
  EXPECT_EQ(text.rfind("HTTP/1.1 200 OK\r\nContent-Type: text/event-stream\r\n", 0), 0u) << text;
  EXPECT_NE(text.find(": heartbeat\n\n: heartbeat\n\n"), std::string::npos) << text;
}

TEST_F(StreamTest, SlowClientIsDroppedWithoutHoldingUpOthers) {
  StartServer({}, /*queue_limit=*/64);
  // The slow client asks for the stream and never reads.
  const int slow = RawConnect(dir_.File("api.sock"));
  ASSERT_GE(slow, 0);
  ASSERT_TRUE(SendAll(slow, "GET /v1/events HTTP/1.1\r\nHost: x\r\n\r\n"));
  ASSERT_TRUE(Eventually([&] { return topic_->subscribers() == 1; }));
  std::atomic<uint64_t> fast_seen{0};
  bool in_order = true;
  constexpr int kEvents = 3000;
  std::thread fast([&] {
    ApiClient client = ApiClient::Unix(dir_.File("api.sock"));
    const Status s = client.Stream("/v1/events", [&](const SseEvent& e) {
      if (e.id != std::to_string(fast_seen + 1)) in_order = false;
      return ++fast_seen < kEvents;
    });
    EXPECT_TRUE(s.ok()) << s.ToString();
  });
  ASSERT_TRUE(Eventually([&] { return topic_->subscribers() == 2; }));
  // 3000 events of 4 KiB: far more than the slow client's socket buffers and queue hold. The
  // publisher stays at most 32 events ahead of the fast client, which so never falls behind.
  const std::string data(4096, 'e');
  for (int i = 0; i < kEvents; ++i) {
    ASSERT_TRUE(Eventually([&] { return i - static_cast<int>(fast_seen.load()) < 32; }));
    topic_->Publish("data", data);
  }
  fast.join();
  EXPECT_EQ(fast_seen.load(), static_cast<uint64_t>(kEvents));
  EXPECT_TRUE(in_order);
  EXPECT_TRUE(Eventually([&] { return server_->server().stats().streams_dropped == 1; }));
  // The dropped client finds its connection closed once it reads what was sent before.
  std::string rest;
  while (true) {
    const std::string piece = ReadFor(slow, std::chrono::seconds(2));
    if (piece.empty()) break;
    rest += piece;
  }
  ::close(slow);
  EXPECT_LT(rest.size(), static_cast<size_t>(kEvents) * data.size());
}

TEST_F(StreamTest, ClientRefusesAnAnswerThatIsNoStream) {
  StartServer();
  ApiClient client = ApiClient::Unix(dir_.File("api.sock"));
  EXPECT_TRUE(FailsWith(client.Stream("/v1/ping", [](const SseEvent&) { return true; }),
                        StatusCode::kDataError, "answered application/json, not an event stream"));
  EXPECT_TRUE(FailsWith(client.Stream("/v1/nope", [](const SseEvent&) { return true; }),
                        StatusCode::kUnavailable,
                        "answered 404 not_found: no route for GET /v1/nope"));
}

TEST_F(StreamTest, StopEndsStreams) {
  StartServer();
  std::promise<Status> result;
  std::thread reader([&] {
    ApiClient client = ApiClient::Unix(dir_.File("api.sock"));
    result.set_value(client.Stream("/v1/events", [](const SseEvent&) { return true; }));
  });
  ASSERT_TRUE(Eventually([&] { return topic_->subscribers() == 1; }));
  EXPECT_TRUE(server_->StopAndWait(std::chrono::seconds(5), std::chrono::seconds(2)));
  reader.join();
  EXPECT_TRUE(FailsWith(result.get_future().get(), StatusCode::kUnavailable, "ended"));
}

TEST(GracefulStop, RequestInFlightIsAnsweredThenTheServerStops) {
  TempDir dir;
  const std::string path = dir.File("api.sock");
  std::promise<void> entered;
  std::promise<void> release;
  std::shared_future<void> released = release.get_future().share();
  Router router;
  ASSERT_TRUE(router
                  .Add("POST", "/v1/slow",
                       [&](const Request&) {
                         entered.set_value();
                         released.wait();
                         return Response::Json({{"done", true}});
                       })
                  .ok());
  ServerOptions options;
  options.unix_socket.path = path;
  // Two threads: the handler holds one while the stop runs on the other.
  auto server = ValueOrFail(RunningServer::Start(std::move(router), options, 2), "start");
  // An idle keep-alive client too: stop closes it at once rather than waiting.
  ApiClient idle = ApiClient::Unix(path);
  EXPECT_EQ(ValueOrFail(idle.Get("/v1/none"), "idle").status, 404);

  std::promise<Result<ClientResponse>> answer;
  std::thread client([&] {
    ApiClient c = ApiClient::Unix(path);
    answer.set_value(c.Request("POST", "/v1/slow", nlohmann::json::object()));
  });
  entered.get_future().wait();
  std::atomic<bool> stopped{false};
  server->server().Stop(std::chrono::seconds(10), [&] { stopped = true; });
  EXPECT_FALSE(std::filesystem::exists(path));  // no new client finds the socket
  EXPECT_TRUE(Eventually([&] { return server->server().stats().connections_open == 1; }));
  EXPECT_FALSE(stopped.load());
  release.set_value();
  client.join();
  const Result<ClientResponse> r = answer.get_future().get();
  ASSERT_TRUE(r.has_value()) << r.error().ToString();
  EXPECT_EQ(r->status, 200);
  EXPECT_EQ(r->Header("Connection"), "close");
  EXPECT_EQ((*r->Json())["done"], true);
  EXPECT_TRUE(Eventually([&] { return stopped.load(); }));
  EXPECT_TRUE(FailsWith(idle.Get("/v1/none"), StatusCode::kUnavailable,
                        "fdmd is not running: no socket at " + path));
}

// A server on `path` (in `io`, run by `runner`) whose one route is never reached in these tests,
// and a raw connection to it carrying a request whose body never finishes arriving: a request in
// flight.
class HalfSentRequest {
 public:
  HalfSentRequest(boost::asio::io_context& io, const std::string& path) {
    Router router;
    EXPECT_TRUE(
        router.Add("POST", "/v1/never", [](const Request&) { return Response::Json({}); }).ok());
    ServerOptions options;
    options.unix_socket.path = path;
    server = ValueOrFail(Server::Start(io, std::move(router), options), "start");
    runner = std::thread([&io] { io.run(); });
    fd = RawConnect(path);
    EXPECT_TRUE(
        SendAll(fd, "POST /v1/never HTTP/1.1\r\nHost: x\r\nContent-Length: 100\r\n\r\nabc"));
    EXPECT_TRUE(Eventually([&] { return server->stats().connections_open == 1; }));
  }
  ~HalfSentRequest() {
    server.reset();
    if (runner.joinable()) runner.join();
    ::close(fd);
  }

  std::unique_ptr<Server> server;
  std::thread runner;
  int fd = -1;
};

TEST(GracefulStop, GraceRunsOutAndTheRequestIsCut) {
  TempDir dir;
  boost::asio::io_context io;
  HalfSentRequest half(io, dir.File("api.sock"));
  const auto start = std::chrono::steady_clock::now();
  std::promise<void> stopped;
  half.server->Stop(std::chrono::milliseconds(200), [&] { stopped.set_value(); });
  EXPECT_EQ(stopped.get_future().wait_for(std::chrono::seconds(3)), std::future_status::ready);
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(3));
  EXPECT_EQ(ReadFor(half.fd, std::chrono::seconds(1)), "");
}

TEST(GracefulStop, DestroyingTheServerCutsAGraceUnderWay) {
  TempDir dir;
  boost::asio::io_context io;
  HalfSentRequest half(io, dir.File("api.sock"));
  half.server->Stop(std::chrono::minutes(10));
  half.server.reset();
  // io.run() returns only when nothing is left: the connection and the grace timer are gone.
  const auto start = std::chrono::steady_clock::now();
  half.runner.join();
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(5));
  EXPECT_EQ(ReadFor(half.fd, std::chrono::seconds(1)), "");
}

}  // namespace
}  // namespace fdm::api
