// The machine endpoints and the event stream through a real server.
#include <future>
#include <thread>

#include <fmt/format.h>

#include "../support/value_or_fail.h"
#include "fdm/sqlite/sqlite.h"
#include "routes_test_util.h"

namespace fdm::routes::testing {
namespace {

using test_support::ValueOrFail;

TEST_F(RoutesTest, MachinesJoinConfigurationRunnerStateAndPlate) {
  Start();
  MachineState p400;
  p400.name = "p400";
  p400.device = "/dev/ttyUSB0";
  p400.link = "connected";
  p400.activity = "printing";
  p400.job = 7;
  p400.link_stats = {{"frames_sent", 1200}, {"rtt_ms", 4.5}};
  control_->SetMachines({p400});

  const json list = Body(Get("/v1/machines"));
  ASSERT_EQ(list["machines"].size(), 2u);
  const json& a = list["machines"][0];
  EXPECT_EQ(a["name"], "p400");
  EXPECT_EQ(a["device"], "usb-serial:A6008isP");
  EXPECT_EQ(a["tty"], "/dev/ttyUSB0");
  EXPECT_EQ(a["baud"], 250000);
  EXPECT_EQ(a["profile"], "p400-t12-270-70-raster");
  EXPECT_EQ(a["envelope_mm"], json({406.4, 355.6, 406.4}));
  EXPECT_EQ(a["link"], "connected");
  EXPECT_EQ(a["activity"], "printing");
  EXPECT_EQ(a["job"], 7);
  EXPECT_EQ(a["link_stats"]["rtt_ms"], 4.5);
  EXPECT_EQ(a["plate_clear"], false) << "a machine never confirmed is not clear";
  const json& b = list["machines"][1];
  EXPECT_EQ(b["name"], "sim");
  EXPECT_EQ(b["link"], "unknown") << "the runner has not reported it";
  EXPECT_TRUE(b["job"].is_null());

  EXPECT_EQ(Body(Get("/v1/machines/sim")), b);
  ExpectRefused({"GET", "/v1/machines/nope"}, 404, "not_found", "no machine 'nope'");
  ExpectRefused({"GET", "/v1/machines/..%2F..%2Fetc"}, 400, "bad_request",
                "the machine '../../etc' is not a name");
  ExpectRefused({"GET", "/v1/machines/.."}, 400, "bad_request", "is not a name");
  ExpectRefused({"GET", "/v1/machines?all=1"}, 400, "bad_request", "unknown query parameter");
}

TEST_F(RoutesTest, PlateClearIsRecordedPublishedAndWakesTheDaemon) {
  Start();
  const api::ClientResponse r = Post("/v1/machines/sim/plate-clear", {{"actor", "dave"}});
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(Body(r)["plate_clear"], true);
  EXPECT_EQ(Body(r)["name"], "sim");
  EXPECT_TRUE(ValueOrFail(checker_->PlateClear("sim"), "plate"));
  EXPECT_FALSE(ValueOrFail(checker_->PlateClear("p400"), "plate"));
  sql::Connection db =
      ValueOrFail(sql::Connection::Open(checker_->database_path(), SQLITE_OPEN_READONLY), "db");
  EXPECT_EQ(ValueOrFail(db.QueryText("SELECT actor FROM plates WHERE machine = 'sim'"), "actor"),
            "dave");
  EXPECT_EQ(control_->wakes.load(), 1);
  const std::vector<api::Event> events = published_->Take();
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].type, "machine");
  EXPECT_EQ(json::parse(events[0].data),
            json({{"machine", "sim"}, {"plate_clear", true}, {"actor", "dave"}}));
  // Without a body the actor is "api".
  ASSERT_EQ(Send({"POST", "/v1/machines/p400/plate-clear"}).status, 200);
  EXPECT_EQ(ValueOrFail(db.QueryText("SELECT actor FROM plates WHERE machine = 'p400'"), "actor"),
            "api");

  ExpectRefused({"POST", "/v1/machines/nope/plate-clear"}, 404, "not_found", "no machine 'nope'");
  ExpectRefused({"POST", "/v1/machines/a%2Fb/plate-clear"}, 400, "bad_request", "is not a name");
  ExpectRefused({"POST", "/v1/machines/sim/plate-clear", json{{"who", "x"}}}, 400, "bad_request",
                "unknown key 'who'");
  ExpectRefused({"POST", "/v1/machines/sim/plate-clear", json{{"actor", 3}}}, 400, "bad_request",
                "actor: expected a string");
  EXPECT_EQ(control_->wakes.load(), 2);
}

TEST_F(RoutesTest, EventStreamCarriesTheRoutesEvents) {
  Start();
  std::promise<std::vector<api::SseEvent>> got;
  std::thread reader([&] {
    api::ClientOptions options;
    options.stream_idle = std::chrono::seconds(10);
    api::ApiClient stream = api::ApiClient::Unix(socket(), options);
    std::vector<api::SseEvent> events;
    const Status s = stream.Stream("/v1/events", [&](const api::SseEvent& e) {
      events.push_back(e);
      return events.size() < 2;
    });
    EXPECT_TRUE(s.ok()) << s.ToString();
    got.set_value(std::move(events));
  });
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  // The test's own subscription is one; the stream's is the second.
  while (topic_->subscribers() < 2 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_EQ(topic_->subscribers(), 2u);
  const int64_t id = SubmitJob("streamed");
  ASSERT_EQ(Send({"POST", "/v1/machines/p400/plate-clear"}).status, 200);
  reader.join();
  const std::vector<api::SseEvent> events = got.get_future().get();
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[0].type, "job");
  EXPECT_EQ(json::parse(events[0].data)["job"], id);
  EXPECT_EQ(events[1].type, "machine");
  EXPECT_EQ(events[1].id, "2");
  ExpectRefused({"GET", "/v1/events?since=3"}, 400, "bad_request", "unknown query parameter");
}

}  // namespace
}  // namespace fdm::routes::testing
