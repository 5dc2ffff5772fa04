// What the endpoint tests share: a real api::Server on a Unix socket in the test's temporary
// folder, serving fdm_routes over a real JobStore in a temporary state directory, with
// TestControl standing in for the daemon's runners (it records each call and applies pause,
// resume and cancel to the store as a runner would). A second connection to the store looks at
// what the requests left behind, and a snapshot of everything they could change shows that a
// refused request changed nothing.
#pragma once

#include <atomic>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "../api/api_test_util.h"
#include "fdm/api/api_client.h"
#include "fdm/api/event_topic.h"
#include "fdm/daemon/config.h"
#include "fdm/jobstore/job_store.h"
#include "fdm/routes/daemon_control.h"
#include "fdm/routes/routes.h"
#include "temp_dir.h"

namespace fdm::routes::testing {

using nlohmann::json;

// The daemon's side as the tests need it: records calls, applies them to the routes' store.
class TestControl : public DaemonControl {
 public:
  explicit TestControl(jobstore::JobStore* store) : store_(store) {}

  void Wake() override { ++wakes; }
  Status Pause(JobId id, std::string_view actor) override;
  Status Resume(JobId id, std::string_view actor) override;
  Status Cancel(JobId id, std::string_view actor) override;
  // Records the request and answers as SetDrive says (Unavailable until it is called).
  Result<DriveResult> Drive(const std::string& machine, const DriveRequest& request) override;
  std::vector<MachineState> Machines() override;
  std::optional<JobProgress> Progress(JobId id) override;

  // "pause 12 alice", one per call, in order.
  std::vector<std::string> calls() const;
  void SetMachines(std::vector<MachineState> machines);
  void SetProgress(JobProgress progress);
  void SetDrive(Result<DriveResult> answer);
  // The machine and request of every Drive call, in order.
  std::vector<std::pair<std::string, DriveRequest>> drives() const;

  std::atomic<int> wakes{0};

 private:
  void Record(std::string call);

  jobstore::JobStore* store_;
  mutable std::mutex mu_;
  std::vector<std::string> calls_;
  std::vector<MachineState> machines_;
  std::map<JobId, JobProgress> progress_;
  Result<DriveResult> drive_answer_ = Status::Unavailable("these tests have no machine to drive");
  std::vector<std::pair<std::string, DriveRequest>> drives_;
};

// Everything a request could change: the jobs (id, state, update time), the event rows, the
// stored parts (rows and files), the state directory's names and the events published.
struct StoreSnapshot {
  std::vector<std::string> jobs;
  int64_t events = 0;
  int64_t part_rows = 0;
  std::vector<std::string> part_files;
  std::vector<std::string> state_files;
  uint64_t published = 0;

  bool operator==(const StoreSnapshot&) const = default;
};

// A request for RoutesTest::Send.
struct Call {
  Call(std::string method_, std::string target_, std::optional<json> body_ = std::nullopt,
       std::optional<std::string> bytes_ = std::nullopt,
       std::string content_type_ = "application/octet-stream")
      : method(std::move(method_)),
        target(std::move(target_)),
        body(std::move(body_)),
        bytes(std::move(bytes_)),
        content_type(std::move(content_type_)) {}

  std::string method;
  std::string target;
  std::optional<json> body;          // sent as application/json
  std::optional<std::string> bytes;  // sent raw with content_type
  std::string content_type;
};

class RoutesTest : public ::testing::Test {
 protected:
  RoutesTest();
  ~RoutesTest() override;

  // Starts the server (after the test has set config_ as it wants).
  void Start();

  api::ClientResponse Send(const Call& call);
  api::ClientResponse Get(const std::string& target) { return Send({"GET", target}); }
  api::ClientResponse Post(const std::string& target, const json& body) {
    return Send({"POST", target, body});
  }
  // POST /v1/parts with `bytes`; the hash answered ("" and a failed test when refused).
  std::string Upload(const std::string& bytes);
  // POST /v1/jobs of one stored part on `machine`; the job's id (0 and a failed test when
  // refused).
  int64_t SubmitJob(const std::string& name, const std::string& machine = "p400",
                    json extra = json::object());

  StoreSnapshot Snapshot();
  // Sends `call`, expects the error `status` and `code` with `message_part` in its message, and
  // that the store is as it was before and passes its integrity check.
  void ExpectRefused(const Call& call, int status, const std::string& code,
                     const std::string& message_part);

  std::string state_dir() const { return dir_.File("state"); }
  std::string socket() const { return dir_.File("api.sock"); }

  fdm::testing::TempDir dir_;
  daemon::Config config_;
  api::ServerLimits limits_;                        // the server's, as Start starts it
  std::atomic<int64_t> now_ms_{1'767'225'600'000};  // 2026-01-01T00:00:00Z
  std::unique_ptr<jobstore::JobStore> store_;       // the routes' connection
  std::unique_ptr<jobstore::JobStore> checker_;     // the test's own connection
  std::shared_ptr<api::EventTopic> topic_;
  std::shared_ptr<api::EventTopic::Subscription> published_;
  std::unique_ptr<TestControl> control_;
  std::unique_ptr<api::testing::RunningServer> server_;
  std::optional<api::ApiClient> client_;
};

// A closed block (12 facets) or sphere as binary or ASCII STL bytes.
std::string BlockStl(double size_mm = 10.0, bool ascii = false);
std::string SphereStl(uint32_t facets);

// The body of an error response's "code" and "message" ("" when it has none).
std::string ErrorCode(const api::ClientResponse& r);
std::string ErrorMessage(const api::ClientResponse& r);
// The body as JSON (null and a failed test when it is not JSON).
json Body(const api::ClientResponse& r);

}  // namespace fdm::routes::testing
