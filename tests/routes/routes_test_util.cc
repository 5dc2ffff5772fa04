#include "routes_test_util.h"

#include <fmt/format.h>

#include "../support/value_or_fail.h"
#include "fdm/mesh/mesh_generators.h"
#include "fdm/mesh/stl_writer.h"
#include "fdm/sqlite/sqlite.h"

namespace fdm::routes::testing {

using jobstore::JobState;
using test_support::ValueOrFail;

void TestControl::Record(std::string call) {
  std::lock_guard lock(mu_);
  calls_.push_back(std::move(call));
}

std::vector<std::string> TestControl::calls() const {
  std::lock_guard lock(mu_);
  return calls_;
}

Status TestControl::Pause(JobId id, std::string_view actor) {
  Record(fmt::format("pause {} {}", id, actor));
  return store_->Transition(id, JobState::kPaused, "paused by the operator", actor);
}

Status TestControl::Resume(JobId id, std::string_view actor) {
  Record(fmt::format("resume {} {}", id, actor));
  FDM_ASSIGN_OR_RETURN(const jobstore::JobDetail detail, store_->Show(id));
  const JobState state = detail.job.state;
  if (state != JobState::kPaused && state != JobState::kInterrupted && !IsFinal(state)) {
    // A runner resumes only what it holds; the store alone would let ready become printing.
    return Status::FailedPrecondition(fmt::format(
        "job {} is {}: only a paused or interrupted job resumes", id, JobStateName(state)));
  }
  return store_->Transition(id, JobState::kPrinting, "resumed by the operator", actor);
}

Status TestControl::Cancel(JobId id, std::string_view actor) {
  Record(fmt::format("cancel {} {}", id, actor));
  return store_->Transition(id, JobState::kCancelled, "cancelled by the operator", actor);
}

std::vector<MachineState> TestControl::Machines() {
  std::lock_guard lock(mu_);
  return machines_;
}

std::optional<JobProgress> TestControl::Progress(JobId id) {
  std::lock_guard lock(mu_);
  const auto it = progress_.find(id);
  if (it == progress_.end()) return std::nullopt;
  return it->second;
}

void TestControl::SetMachines(std::vector<MachineState> machines) {
  std::lock_guard lock(mu_);
  machines_ = std::move(machines);
}

void TestControl::SetProgress(JobProgress progress) {
  std::lock_guard lock(mu_);
  progress_[progress.job] = std::move(progress);
}

Result<DriveResult> TestControl::Drive(const std::string& machine, const DriveRequest& request) {
  std::lock_guard lock(mu_);
  drives_.emplace_back(machine, request);
  return drive_answer_;
}

void TestControl::SetDrive(Result<DriveResult> answer) {
  std::lock_guard lock(mu_);
  drive_answer_ = std::move(answer);
}

std::vector<std::pair<std::string, DriveRequest>> TestControl::drives() const {
  std::lock_guard lock(mu_);
  return drives_;
}

RoutesTest::RoutesTest() {
  config_.file = dir_.File("fdmd.conf");
  config_.state_directory = state_dir();
  config_.api.socket = socket();
  config_.queue.max_parts_bytes = 256 * 1024;
  daemon::MachineConfig p400;
  p400.name = "p400";
  p400.device = "usb-serial:A6008isP";
  p400.profile = "p400-t12-270-70-raster";
  p400.envelope_mm = {406.4, 355.6, 406.4};
  daemon::MachineConfig sim;
  sim.name = "sim";
  sim.device = "/dev/pts/3";
  sim.baud = 115200;
  sim.profile = "sim-profile";
  sim.envelope_mm = {200, 200, 150};
  config_.machines = {p400, sim};
}

RoutesTest::~RoutesTest() {
  client_.reset();
  server_.reset();  // before the store and the control its handlers use
}

void RoutesTest::Start() {
  jobstore::JobStoreOptions options;
  options.clock = [this] { return now_ms_.load(); };
  options.max_parts_bytes = config_.queue.max_parts_bytes;
  store_ = std::make_unique<jobstore::JobStore>(
      ValueOrFail(jobstore::JobStore::Open(state_dir(), options), "open the store"));
  checker_ = std::make_unique<jobstore::JobStore>(
      ValueOrFail(jobstore::JobStore::Open(state_dir(), options), "open the checking store"));
  topic_ = std::make_shared<api::EventTopic>();
  published_ = topic_->Subscribe(nullptr);
  control_ = std::make_unique<TestControl>(store_.get());

  RoutesContext context;
  context.store = store_.get();
  context.control = control_.get();
  context.events = topic_;
  context.config = &config_;
  context.clock = [this] { return now_ms_.load(); };
  context.version = "0.1.0-test";
  context.started_unix_ms = now_ms_.load() - 90'000;
  api::Router router;
  const Status added = AddRoutes(router, std::move(context));
  ASSERT_TRUE(added.ok()) << added.ToString();
  api::ServerOptions server;
  server.unix_socket.path = socket();
  server.limits = limits_;
  server_ = ValueOrFail(api::testing::RunningServer::Start(std::move(router), server), "start");
  client_.emplace(api::ApiClient::Unix(socket()));
}

api::ClientResponse RoutesTest::Send(const Call& call) {
  Result<api::ClientResponse> r =
      call.bytes ? client_->RequestBytes(call.method, call.target, *call.bytes, call.content_type)
                 : client_->Request(call.method, call.target, call.body);
  return ValueOrFail(std::move(r), fmt::format("{} {}", call.method, call.target));
}

std::string RoutesTest::Upload(const std::string& bytes) {
  const api::ClientResponse r = Send({"POST", "/v1/parts", std::nullopt, bytes});
  if (r.status != 201) {
    ADD_FAILURE() << "upload: " << r.status << " " << r.body;
    return "";
  }
  return Body(r).value("hash", "");
}

int64_t RoutesTest::SubmitJob(const std::string& name, const std::string& machine, json extra) {
  json body = {{"name", name},
               {"machine", machine},
               {"parts", {{{"name", name + ".stl"}, {"hash", Upload(BlockStl())}}}}};
  body.update(extra);
  const api::ClientResponse r = Post("/v1/jobs", body);
  if (r.status != 201) {
    ADD_FAILURE() << "submit " << name << ": " << r.status << " " << r.body;
    return 0;
  }
  return Body(r).value("id", int64_t{0});
}

StoreSnapshot RoutesTest::Snapshot() {
  StoreSnapshot s;
  jobstore::ListQuery all;
  all.limit = jobstore::kMaxListLimit;
  const jobstore::ListPage page = ValueOrFail(checker_->List(all), "list");
  for (const jobstore::JobRecord& j : page.jobs) {
    s.jobs.push_back(fmt::format("{} {} {} {} {}", j.id, JobStateName(j.state), j.updated_unix_ms,
                                 j.name, j.part_count));
  }
  sql::Connection db =
      ValueOrFail(sql::Connection::Open(checker_->database_path(), SQLITE_OPEN_READONLY), "db");
  s.events = ValueOrFail(db.QueryInt("SELECT count(*) FROM job_events"), "events");
  s.part_rows = ValueOrFail(db.QueryInt("SELECT count(*) FROM parts"), "parts");
  s.part_files = fdm::testing::Names(checker_->parts().directory());
  s.state_files = fdm::testing::Names(state_dir());
  s.published = topic_->last_id();
  return s;
}

void RoutesTest::ExpectRefused(const Call& call, int status, const std::string& code,
                               const std::string& message_part) {
  const StoreSnapshot before = Snapshot();
  const api::ClientResponse r = Send(call);
  EXPECT_EQ(r.status, status) << call.method << " " << call.target << ": " << r.body;
  EXPECT_EQ(ErrorCode(r), code) << r.body;
  EXPECT_NE(ErrorMessage(r).find(message_part), std::string::npos)
      << "'" << message_part << "' not in: " << r.body;
  EXPECT_EQ(Snapshot(), before) << call.method << " " << call.target << " changed the store";
  EXPECT_EQ(ValueOrFail(checker_->IntegrityCheck(), "integrity"), "ok");
}

std::string BlockStl(double size_mm, bool ascii) {
  mesh::StlWriteOptions options;
  options.format = ascii ? mesh::StlFormat::kAscii : mesh::StlFormat::kBinary;
  return mesh::StlBytes(mesh::MakeBlock({0, 0, 0}, {size_mm, size_mm, size_mm}), options);
}

std::string SphereStl(uint32_t facets) {
  return mesh::StlBytes(mesh::MakeSphere({0, 0, 10}, 10, facets));
}

std::string ErrorCode(const api::ClientResponse& r) {
  const json body = json::parse(r.body, nullptr, false);
  if (!body.is_object() || !body.contains("error")) return "";
  return body["error"].value("code", "");
}

std::string ErrorMessage(const api::ClientResponse& r) {
  const json body = json::parse(r.body, nullptr, false);
  if (!body.is_object() || !body.contains("error")) return "";
  return body["error"].value("message", "");
}

json Body(const api::ClientResponse& r) {
  json body = json::parse(r.body, nullptr, false);
  if (body.is_discarded()) {
    ADD_FAILURE() << "not JSON: " << r.body;
    return nullptr;
  }
  return body;
}

}  // namespace fdm::routes::testing
