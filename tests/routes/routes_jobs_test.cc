// The job endpoints through a real server: submit (stored parts and files on the server), list,
// detail, pause, resume, cancel, delete; every refusal leaves the store as it was.
#include <fstream>

#include <fmt/format.h>

#include "../support/value_or_fail.h"
#include "fdm/routes/iso_time.h"
#include "routes_test_util.h"
#include "scoped_time_zone.h"

namespace fdm::routes::testing {
namespace {

using jobstore::JobState;
using test_support::ValueOrFail;

void WriteFile(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out << bytes;
}

TEST_F(RoutesTest, SubmitAnswersTheJobStoresItAndWakesTheDaemon) {
  Start();
  const std::string hash = Upload(BlockStl());
  const std::string file = dir_.File("sphere.stl");
  WriteFile(file, SphereStl(500));
  const json request = {{"name", "bracket"},
                        {"machine", "sim"},
                        {"method", "conventional"},
                        {"priority", 5},
                        {"not_before", "2026-12-17T02:00:00+01:00"},
                        {"actor", "alice"},
                        {"parts",
                         {{{"name", "block.stl"}, {"hash", hash}, {"corner_mm", {10, 20.5, 0}}},
                          {{"name", "sphere.stl"}, {"path", file}}}}};
  const api::ClientResponse r = Post("/v1/jobs", request);
  ASSERT_EQ(r.status, 201) << r.body;
  const json job = Body(r);
  const int64_t id = job["id"];
  EXPECT_EQ(r.Header("Location"), fmt::format("/v1/jobs/{}", id));
  EXPECT_EQ(job["name"], "bracket");
  EXPECT_EQ(job["state"], "queued");
  EXPECT_EQ(job["machine"], "sim");
  EXPECT_EQ(job["profile"], "sim-profile") << "the machine's configured profile";
  EXPECT_EQ(job["method"], "conventional");
  EXPECT_EQ(job["priority"], 5);
  EXPECT_EQ(job["not_before"], "2026-12-17T01:00:00.000Z");
  EXPECT_EQ(job["not_before_unix_ms"], 1'797'469'200'000);
  EXPECT_EQ(job["created"], "2026-01-01T00:00:00.000Z");
  EXPECT_EQ(job["part_count"], 2);
  ASSERT_EQ(job["parts"].size(), 2u);
  EXPECT_EQ(job["parts"][0]["hash"], hash);
  EXPECT_EQ(job["parts"][0]["corner_mm"], json({10, 20.5, 0}));
  EXPECT_TRUE(job["parts"][1]["corner_mm"].is_null());
  EXPECT_EQ(
      fdm::testing::Contents(store_->parts().PathOf(job["parts"][1]["hash"].get<std::string>())),
      SphereStl(500))
      << "a file part is stored by its hash";
  ASSERT_EQ(job["events"].size(), 1u);
  EXPECT_EQ(job["events"][0]["actor"], "alice");
  EXPECT_TRUE(job["events"][0]["from"].is_null());
  EXPECT_TRUE(job["progress"].is_null());
  EXPECT_EQ(control_->wakes.load(), 1);

  // The store holds what was answered.
  const jobstore::JobDetail stored = ValueOrFail(checker_->Show(id), "show");
  EXPECT_EQ(stored.job.method, "conventional");
  EXPECT_EQ(stored.job.not_before_unix_ms, 1'797'469'200'000);
  // One "job" event published.
  const std::vector<api::Event> events = published_->Take();
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].type, "job");
  EXPECT_EQ(json::parse(events[0].data),
            json({{"job", id}, {"state", "queued"}, {"reason", "submitted"}, {"actor", "alice"}}));
}

TEST_F(RoutesTest, SubmitWithoutStartTimeFollowsTheQueuePolicy) {
  const ScopedTimeZone paris("CET-1CEST,M3.5.0,M10.5.0/3");
  config_.queue.default_not_before = std::chrono::minutes(2 * 60);
  Start();
  // 2026-01-01T00:00Z is 01:00 in Paris: the next 02:00 there is 01:00Z the same day.
  const int64_t policy = SubmitJob("overnight");
  EXPECT_EQ(ValueOrFail(checker_->Show(policy), "show").job.not_before_unix_ms, 1'767'229'200'000);
  // "not_before": null asks for at once, whatever the policy.
  const int64_t now = SubmitJob("now", "p400", {{"not_before", nullptr}});
  EXPECT_FALSE(ValueOrFail(checker_->Show(now), "show").job.not_before_unix_ms.has_value());
}

TEST_F(RoutesTest, SubmitRefusesBadRequestsAndStoresNothing) {
  Start();
  const std::string hash = Upload(BlockStl());
  const json part = {{"name", "a.stl"}, {"hash", hash}};
  const json good = {{"name", "j"}, {"machine", "p400"}, {"parts", {part}}};
  auto with = [&](const json& patch) {
    json body = good;
    body.update(patch);
    return Call{"POST", "/v1/jobs", body};
  };
  ExpectRefused({"POST", "/v1/jobs", std::nullopt, "{\"name\": ", "application/json"}, 400,
                "bad_request", "malformed JSON at line 1");
  ExpectRefused({"POST", "/v1/jobs", std::nullopt, "", "application/json"}, 400, "bad_request",
                "body is empty");
  ExpectRefused({"POST", "/v1/jobs", json::array()}, 400, "bad_request",
                "the body: expected an object, found an array");
  ExpectRefused(with({{"colour", "red"}}), 400, "bad_request", "unknown key 'colour'");
  ExpectRefused(with({{"parts", {{{"name", "a"}, {"hash", hash}, {"size", 1}}}}}), 400,
                "bad_request", "parts[0]: unknown key 'size'");
  ExpectRefused(with({{"priority", "high"}}), 400, "bad_request",
                "priority: expected an integer, found a string");
  ExpectRefused(with({{"priority", 1.5}}), 400, "bad_request", "priority: expected an integer");
  ExpectRefused(with({{"priority", 5000}}), 400, "bad_request", "priority: 5000 is not -1000");
  ExpectRefused(with({{"name", 12}}), 400, "bad_request", "name: expected a string");
  ExpectRefused(with({{"method", "adaptive"}}), 400, "bad_request", "'adaptive' is not local");
  ExpectRefused(with({{"not_before", "2026-12-17T02:00:00"}}), 400, "bad_request",
                "not_before: '2026-12-17T02:00:00' is not an ISO 8601 time");
  ExpectRefused(with({{"not_before", 1797469200000}}), 400, "bad_request",
                "not_before: expected a string");
  ExpectRefused(with({{"parts", json::array()}}), 400, "bad_request", "1 to 64 parts");
  ExpectRefused(with({{"parts", part}}), 400, "bad_request", "found an object");
  ExpectRefused(with({{"parts", {{{"name", "a"}, {"hash", hash}, {"corner_mm", {1, 2}}}}}}), 400,
                "bad_request", "parts[0].corner_mm: expected an array of 3 numbers");
  ExpectRefused(with({{"parts", {{{"name", "a"}, {"hash", hash}, {"corner_mm", {1, "2", 3}}}}}}),
                400, "bad_request", "parts[0].corner_mm[1]: expected a number");
  ExpectRefused(with({{"parts", {{{"name", "a"}, {"hash", hash}, {"path", "/x"}}}}}), 400,
                "bad_request", "not both");
  ExpectRefused(with({{"parts", {{{"name", "a"}}}}}), 400, "bad_request", "has neither");
  ExpectRefused(with({{"parts", {{{"hash", hash}}}}}), 400, "bad_request", "no \"name\"");
  ExpectRefused(with({{"parts", {{{"name", "a"}, {"hash", "ABC"}}}}}), 400, "bad_request",
                "'ABC' is not a part hash");
  ExpectRefused(with({{"parts", {{{"name", "a"}, {"hash", "0123456789abcdef"}}}}}), 400,
                "unknown_part", "parts[0].hash: no stored part 0123456789abcdef");
  ExpectRefused(with({{"machine", "nope"}}), 400, "unknown_machine",
                "'nope' is not configured (machines: p400, sim)");
  ExpectRefused(with({{"actor", std::string(65, 'a')}}), 400, "bad_request", "actor: 65 bytes");
  ExpectRefused(with({{"actor", "bad\nactor"}}), 400, "bad_request", "control character");
  json no_machine = good;
  no_machine.erase("machine");
  ExpectRefused({"POST", "/v1/jobs", no_machine}, 400, "bad_request", "no \"machine\"");
  ExpectRefused({"POST", "/v1/jobs?x=1", good}, 400, "bad_request", "unknown query parameter");
  EXPECT_EQ(control_->wakes.load(), 0);
}

TEST_F(RoutesTest, SubmitRefusesPathTraversalInNames) {
  Start();
  const std::string hash = Upload(BlockStl());
  const json part = {{"name", "a.stl"}, {"hash", hash}};
  ExpectRefused(
      {"POST", "/v1/jobs", json{{"name", "../x"}, {"machine", "p400"}, {"parts", {part}}}}, 400,
      "bad_request", "name '../x' is not a name");
  ExpectRefused(
      {"POST", "/v1/jobs", json{{"name", "j"}, {"machine", "../p400"}, {"parts", {part}}}}, 400,
      "bad_request", "machine '../p400' is not a name");
  ExpectRefused({"POST", "/v1/jobs",
                 json{{"name", "j"},
                      {"machine", "p400"},
                      {"parts", {{{"name", "../../etc/passwd"}, {"hash", hash}}}}}},
                400, "bad_request", "parts[0].name '../../etc/passwd' is not a name");
  ExpectRefused({"POST", "/v1/jobs", json{{"name", "a/b"}, {"machine", "p400"}, {"parts", {part}}}},
                400, "bad_request", "is not a name");
  ExpectRefused(
      {"POST", "/v1/jobs", json{{"name", ".hidden"}, {"machine", "p400"}, {"parts", {part}}}}, 400,
      "bad_request", "is not a name");
}

TEST_F(RoutesTest, SubmitChecksFilePartsBeforeStoringAny) {
  Start();
  const std::string good = dir_.File("good.stl");
  WriteFile(good, BlockStl());
  const std::string broken = dir_.File("broken.stl");
  WriteFile(broken, "solid x\nfacet normal 0 0 1\nouter loop\nvertex 1 2 oops\nendloop\n");
  const std::string big = dir_.File("big.stl");
  WriteFile(big, SphereStl(8000));
  const std::string folder = dir_.File("folder");
  std::filesystem::create_directories(folder);
  auto job = [&](const std::string& path) {
    // The good file first: it must not be stored when the second part is refused.
    return Call{
        "POST", "/v1/jobs",
        json{{"name", "j"},
             {"machine", "p400"},
             {"parts", {{{"name", "good"}, {"path", good}}, {{"name", "bad"}, {"path", path}}}}}};
  };
  ExpectRefused(job(broken), 400, "bad_stl", "parts[1].path: " + broken + ":4: expected a number");
  ExpectRefused(job(folder), 400, "unreadable_part", "is a folder");
  ExpectRefused(job("/dev/zero"), 400, "unreadable_part", "/dev/zero: not a regular file");
  ExpectRefused(job(dir_.File("missing.stl")), 400, "unreadable_part", "No such file");
  ExpectRefused(job("relative/part.stl"), 400, "bad_request", "not an absolute path");
  ExpectRefused(job(""), 400, "bad_request", "parts[1].path: 0 bytes; a path on the server");
  ExpectRefused(job("/" + std::string(5000, 'a')), 400, "bad_request", "5001 bytes");
  ExpectRefused(job(big), 413, "payload_too_large", "over the limit");
  // Two files that fit alone but not together.
  const std::string half = dir_.File("half.stl");
  WriteFile(half, SphereStl(3000));  // 150,084 bytes; two are over 256 KiB
  ExpectRefused(
      {"POST", "/v1/jobs",
       json{{"name", "j"},
            {"machine", "p400"},
            {"parts", {{{"name", "a"}, {"path", half}}, {{"name", "b"}, {"path", half}}}}}},
      413, "payload_too_large", "parts[1].path: with this file the job's parts hold");
  EXPECT_TRUE(fdm::testing::Names(store_->parts().directory()).empty());
}

TEST_F(RoutesTest, SubmitRefusedForAStoredPartStoresNoFileOfIt) {
  Start();
  const std::string good = dir_.File("good.stl");
  WriteFile(good, BlockStl());
  // A file part first, then a hash no upload stored: the file is not stored either.
  ExpectRefused({"POST", "/v1/jobs",
                 json{{"name", "j"},
                      {"machine", "p400"},
                      {"parts",
                       {{{"name", "good"}, {"path", good}},
                        {{"name", "gone"}, {"hash", "0123456789abcdef"}}}}}},
                400, "unknown_part", "parts[1].hash: no stored part");
  // A stored part and a file that together pass the bound.
  const std::string stored = Upload(SphereStl(3000));
  const std::string file = dir_.File("other.stl");
  WriteFile(file, SphereStl(3001));
  ExpectRefused(
      {"POST", "/v1/jobs",
       json{{"name", "j"},
            {"machine", "p400"},
            {"parts", {{{"name", "a"}, {"path", file}}, {{"name", "b"}, {"hash", stored}}}}}},
      413, "payload_too_large", "parts[0].path: with this file the job's parts hold");
}

TEST_F(RoutesTest, ListPagesFiltersAndRefusesBadParameters) {
  Start();
  std::vector<int64_t> ids;
  for (int i = 0; i < 5; ++i) {
    now_ms_ += 1000;
    ids.push_back(SubmitJob(fmt::format("job-{}", i), i % 2 ? "sim" : "p400"));
  }
  ASSERT_TRUE(checker_->Transition(ids[1], JobState::kSlicing, "", "test").ok());
  ASSERT_TRUE(checker_->Transition(ids[2], JobState::kCancelled, "", "test").ok());

  json page = Body(Get("/v1/jobs?limit=2"));
  ASSERT_EQ(page["jobs"].size(), 2u);
  EXPECT_EQ(page["jobs"][0]["id"], ids[4]) << "newest first";
  EXPECT_EQ(page["jobs"][1]["id"], ids[3]);
  EXPECT_EQ(page["jobs"][0]["created"], "2026-01-01T00:00:05.000Z");
  EXPECT_EQ(page["jobs"][0]["part_count"], 1);
  EXPECT_TRUE(page["jobs"][0]["checkpoint"].is_null());
  EXPECT_FALSE(page["jobs"][0].contains("parts")) << "the list has no detail";
  ASSERT_EQ(page["next_before"], ids[3]);
  page = Body(Get(fmt::format("/v1/jobs?limit=2&before={}", ids[3])));
  ASSERT_EQ(page["jobs"].size(), 2u);
  EXPECT_EQ(page["jobs"][0]["id"], ids[2]);
  page = Body(Get(fmt::format("/v1/jobs?limit=2&before={}", ids[1])));
  ASSERT_EQ(page["jobs"].size(), 1u);
  EXPECT_TRUE(page["next_before"].is_null());

  page = Body(Get("/v1/jobs?state=slicing,cancelled"));
  ASSERT_EQ(page["jobs"].size(), 2u);
  EXPECT_EQ(page["jobs"][0]["state"], "cancelled");
  EXPECT_EQ(page["jobs"][1]["state"], "slicing");
  page = Body(Get("/v1/jobs?machine=sim"));
  ASSERT_EQ(page["jobs"].size(), 2u);
  page = Body(Get("/v1/jobs?state=queued&machine=p400"));
  ASSERT_EQ(page["jobs"].size(), 2u);  // job-0 and job-4; job-2 is cancelled
  page = Body(Get("/v1/jobs"));
  EXPECT_EQ(page["jobs"].size(), 5u);

  ExpectRefused({"GET", "/v1/jobs?state=running"}, 400, "bad_request",
                "state: 'running' is not a job state (queued, slicing");
  ExpectRefused({"GET", "/v1/jobs?state=queued,"}, 400, "bad_request", "'' is not a job state");
  ExpectRefused({"GET", "/v1/jobs?limit=0"}, 400, "bad_request", "limit 0 is not 1 to 1000");
  ExpectRefused({"GET", "/v1/jobs?limit=1001"}, 400, "bad_request", "limit 1001 is not 1 to 1000");
  ExpectRefused({"GET", "/v1/jobs?limit=ten"}, 400, "bad_request", "limit 'ten' is not a decimal");
  ExpectRefused({"GET", "/v1/jobs?before="}, 400, "bad_request", "before '' is not a positive");
  ExpectRefused({"GET", "/v1/jobs?before=-1"}, 400, "bad_request", "before '-1'");
  ExpectRefused({"GET", "/v1/jobs?machine=..%2Fx"}, 400, "bad_request", "'../x' is not a name");
  ExpectRefused({"GET", "/v1/jobs?sort=name"}, 400, "bad_request",
                "unknown query parameter 'sort' (known: state, machine, limit, before)");
}

TEST_F(RoutesTest, DetailHasPartsEventsStepsAndProgress) {
  Start();
  const int64_t id = SubmitJob("detail");
  for (JobState s : {JobState::kSlicing, JobState::kReady, JobState::kPrinting}) {
    ASSERT_TRUE(checker_->Transition(id, s, "", "runner").ok());
  }
  ASSERT_TRUE(checker_->RecordCheckpoint(id, 49, 0).ok());
  ASSERT_TRUE(checker_->RecordCheckpoint(id, 99, 1).ok());
  control_->SetProgress({id, "p400", 99, 1000, 1, 10, 12.5, 112.5, 1'767'225'712'500});

  const json job = Body(Get(fmt::format("/v1/jobs/{}", id)));
  EXPECT_EQ(job["state"], "printing");
  ASSERT_EQ(job["events"].size(), 4u);
  EXPECT_EQ(job["events"][3]["from"], "ready");
  EXPECT_EQ(job["events"][3]["to"], "printing");
  EXPECT_EQ(job["events"][3]["actor"], "runner");
  ASSERT_EQ(job["steps"].size(), 2u);
  EXPECT_EQ(job["steps"][1], json({{"z_step", 1},
                                   {"command_index", 99},
                                   {"at", "2026-01-01T00:00:00.000Z"},
                                   {"at_unix_ms", 1'767'225'600'000}}));
  EXPECT_EQ(job["checkpoint"]["command_index"], 99);
  EXPECT_EQ(job["progress"]["commands_executed"], 99);
  EXPECT_EQ(job["progress"]["z_steps"], 10);
  EXPECT_EQ(job["progress"]["remaining_s"], 112.5);
  EXPECT_EQ(job["progress"]["finish_by"], "2026-01-01T00:01:52.500Z");

  for (const std::string bad : {"12abc", "-1", "0", "01", "1e3", "99999999999999999999", "%20"}) {
    ExpectRefused({"GET", "/v1/jobs/" + bad}, 400, "bad_request", "is not a positive decimal");
  }
  ExpectRefused({"GET", "/v1/jobs/999"}, 404, "not_found", "no job 999");
}

TEST_F(RoutesTest, PauseResumeCancelGoThroughTheDaemon) {
  Start();
  const int64_t id = SubmitJob("run");
  for (JobState s : {JobState::kSlicing, JobState::kReady, JobState::kPrinting}) {
    ASSERT_TRUE(checker_->Transition(id, s, "", "runner").ok());
  }
  api::ClientResponse r = Post(fmt::format("/v1/jobs/{}/pause", id), {{"actor", "bob"}});
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(Body(r)["state"], "paused");
  EXPECT_EQ(Body(r)["events"].back()["actor"], "bob");
  r = Send({"POST", fmt::format("/v1/jobs/{}/resume", id)});
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(Body(r)["state"], "printing");
  r = Send({"POST", fmt::format("/v1/jobs/{}/cancel", id)});
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(Body(r)["state"], "cancelled");
  EXPECT_EQ(control_->calls(), (std::vector<std::string>{fmt::format("pause {} bob", id),
                                                         fmt::format("resume {} api", id),
                                                         fmt::format("cancel {} api", id)}));
  EXPECT_EQ(topic_->last_id(), 1u) << "the daemon publishes its own changes; only the submission";
}

TEST_F(RoutesTest, ControlInTheWrongStateIsAConflictAndChangesNothing) {
  Start();
  const int64_t done = SubmitJob("done");
  for (JobState s : {JobState::kSlicing, JobState::kReady, JobState::kPrinting, JobState::kDone}) {
    ASSERT_TRUE(checker_->Transition(done, s, "", "runner").ok());
  }
  const int64_t queued = SubmitJob("queued");
  const std::string d = std::to_string(done);
  ExpectRefused({"POST", "/v1/jobs/" + d + "/resume"}, 409, "conflict",
                "job " + d + " is done: it cannot become printing (done is final)");
  ExpectRefused({"POST", "/v1/jobs/" + d + "/cancel"}, 409, "conflict", "job " + d + " is done");
  ExpectRefused({"POST", fmt::format("/v1/jobs/{}/pause", queued)}, 409, "conflict",
                fmt::format("job {} is queued: it cannot become paused", queued));
  ExpectRefused({"POST", fmt::format("/v1/jobs/{}/resume", queued)}, 409, "conflict",
                "only a paused or interrupted job resumes");
  ExpectRefused({"POST", "/v1/jobs/999/pause"}, 404, "not_found", "no job 999");
  ExpectRefused({"POST", "/v1/jobs/abc/pause"}, 400, "bad_request", "'abc' is not a positive");
  ExpectRefused({"POST", "/v1/jobs/" + d + "/pause", json{{"reason", "x"}}}, 400, "bad_request",
                "unknown key 'reason' (known: actor)");
  ExpectRefused({"POST", "/v1/jobs/" + d + "/pause", std::nullopt, "[1", "application/json"}, 400,
                "bad_request", "malformed JSON");
  EXPECT_EQ(control_->calls().size(), 5u) << "only well-formed requests reach the daemon";
}

TEST_F(RoutesTest, DeleteRemovesAFinishedJobWithItsHistory) {
  Start();
  const int64_t id = SubmitJob("old");
  for (JobState s : {JobState::kSlicing, JobState::kReady, JobState::kPrinting}) {
    ASSERT_TRUE(checker_->Transition(id, s, "", "runner").ok());
  }
  ASSERT_TRUE(checker_->RecordCheckpoint(id, 10, 0).ok());
  const int64_t keep = SubmitJob("keep");
  const std::string path = fmt::format("/v1/jobs/{}", id);
  ExpectRefused({"DELETE", path}, 409, "conflict",
                fmt::format("job {} is printing: only a done, failed or cancelled job can be "
                            "deleted (cancel it first)",
                            id));
  ASSERT_TRUE(checker_->Transition(id, JobState::kFailed, "", "runner").ok());
  const StoreSnapshot before = Snapshot();
  api::ClientResponse r = Send({"DELETE", path, json{{"actor", "carol"}}});
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(Body(r), json({{"deleted", id}}));
  EXPECT_EQ(Get(path).status, 404);
  EXPECT_EQ(Snapshot().events, before.events - 5) << "its five events went with it";
  EXPECT_EQ(Snapshot().part_files, before.part_files) << "stored parts stay";
  EXPECT_EQ(ValueOrFail(checker_->Show(keep), "show").events.size(), 1u);
  EXPECT_EQ(ValueOrFail(checker_->IntegrityCheck(), "integrity"), "ok");
  std::vector<api::Event> events = published_->Take();
  ASSERT_FALSE(events.empty());
  EXPECT_EQ(json::parse(events.back().data),
            json({{"job", id}, {"state", "deleted"}, {"reason", "deleted"}, {"actor", "carol"}}));
  ExpectRefused({"DELETE", path}, 404, "not_found", fmt::format("no job {}", id));
  ExpectRefused({"DELETE", "/v1/jobs/1x"}, 400, "bad_request", "not a positive decimal");
}

TEST_F(RoutesTest, StatusCountsJobsByState) {
  Start();
  const int64_t a = SubmitJob("a");
  SubmitJob("b");
  ASSERT_TRUE(checker_->Transition(a, JobState::kCancelled, "", "test").ok());
  now_ms_ += 5000;
  const json status = Body(Get("/v1/status"));
  EXPECT_EQ(status["version"], "0.1.0-test");
  EXPECT_EQ(status["uptime_s"], 95.0);
  EXPECT_EQ(status["started"], "2025-12-31T23:58:30.000Z");
  EXPECT_EQ(status["machines"], 2);
  EXPECT_EQ(status["jobs_total"], 2);
  EXPECT_EQ(status["jobs"]["queued"], 1);
  EXPECT_EQ(status["jobs"]["cancelled"], 1);
  EXPECT_EQ(status["jobs"]["printing"], 0);
  EXPECT_EQ(status["jobs"].size(), 9u);
  ExpectRefused({"GET", "/v1/status?verbose=1"}, 400, "bad_request", "takes none");
  ExpectRefused({"PUT", "/v1/status"}, 405, "method_not_allowed", "");
}

}  // namespace
}  // namespace fdm::routes::testing
