// Fuzz target: fdmd's endpoints (daemon/routes) behind the router, on a real job store in a
// temporary state directory. Each input is a request: its method on the first line, its target
// on the second, and the rest its body (sent as JSON, or as STL bytes to /v1/parts and as a
// program to /v1/programs). Checks: every answer is a status the API documents, an error carries
// the one error shape with a known code, and a refused request changes nothing: the number of
// jobs and events is the same before and after (a 2xx may add).
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <memory>
#include <set>
#include <string>
#include <string_view>

#include "fdm/api/event_topic.h"
#include "fdm/api/router.h"
#include "fdm/jobstore/job_store.h"
#include "fdm/routes/routes.h"
#include "fuzz_check.h"

namespace {

using namespace fdm;

// The daemon's side, refusing what needs a running machine.
class IdleDaemon final : public routes::DaemonControl {
 public:
  void Wake() override {}
  Status Pause(routes::JobId, std::string_view) override { return Busy(); }
  Status Resume(routes::JobId, std::string_view) override { return Busy(); }
  Status Cancel(routes::JobId, std::string_view) override { return Busy(); }
  Result<routes::DriveResult> Drive(const std::string&, const routes::DriveRequest&) override {
    return Busy();
  }
  std::vector<routes::MachineState> Machines() override { return {}; }
  std::optional<routes::JobProgress> Progress(routes::JobId) override { return std::nullopt; }

 private:
  static Status Busy() { return Status::FailedPrecondition("no machine runs in this test"); }
};

struct World {
  std::string dir;
  std::unique_ptr<jobstore::JobStore> store;
  IdleDaemon control;
  daemon::Config config;
  api::Router router;

  World() {
    dir = (std::filesystem::temp_directory_path() / ("routes_fuzz_" + std::to_string(::getpid())))
              .string();
    std::filesystem::remove_all(dir);
    jobstore::JobStoreOptions options;
    options.durability = jobstore::Durability::kProcessCrash;
    options.max_parts_bytes = 1 << 20;
    Result<jobstore::JobStore> s = jobstore::JobStore::Open(dir + "/state", options);
    FUZZ_CHECK(s.has_value());
    store = std::make_unique<jobstore::JobStore>(std::move(*s));
    config.state_directory = dir + "/state";
    config.queue.max_parts_bytes = 1 << 20;
    daemon::MachineConfig m;
    m.name = "m0";
    m.device = "/dev/null";
    m.profile = "p400-t12-270-70-raster";
    m.envelope_mm = {254, 254, 254};
    config.machines.push_back(m);
    routes::RoutesContext c;
    c.store = store.get();
    c.control = &control;
    c.events = std::make_shared<api::EventTopic>(16);
    c.config = &config;
    c.clock = [] { return int64_t{1'767'225'600'000}; };
    FUZZ_CHECK(routes::AddRoutes(router, std::move(c)).ok());
  }
  ~World() { std::filesystem::remove_all(dir); }

  // Jobs and events in the store.
  std::pair<size_t, size_t> Count() {
    jobstore::ListQuery q;
    q.limit = jobstore::kMaxListLimit;
    Result<jobstore::ListPage> page = store->List(q);
    FUZZ_CHECK(page.has_value());
    size_t events = 0;
    for (const jobstore::JobRecord& j : page->jobs) {
      Result<jobstore::JobDetail> d = store->Show(j.id);
      FUZZ_CHECK(d.has_value());
      events += d->events.size();
    }
    return {page->jobs.size(), events};
  }
};

World& TheWorld() {
  static World world;
  return world;
}

const std::set<int> kStatuses = {200, 201, 204, 400, 404, 405, 409, 413, 415, 500, 503};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size > 64 * 1024) return 0;
  World& w = TheWorld();
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  const size_t first = input.find('\n');
  if (first == std::string_view::npos) return 0;
  const size_t second = input.find('\n', first + 1);
  if (second == std::string_view::npos) return 0;
  api::Request request;
  request.method = std::string(input.substr(0, first));
  request.target = std::string(input.substr(first + 1, second - first - 1));
  request.body = std::string(input.substr(second + 1));
  if (request.method.empty() || request.target.empty() || request.target[0] != '/') return 0;
  if (request.target.starts_with("/v1/jobs") && request.target.size() > 8 &&
      request.method == "POST" && request.target.find("/pause") == std::string::npos) {
    // Submissions may name files on this machine: keep the fuzzer to stored parts.
    if (request.body.find("\"path\"") != std::string::npos) return 0;
  }
  const bool upload =
      request.target.starts_with("/v1/parts") || request.target.starts_with("/v1/programs");
  request.headers.emplace_back("Content-Type",
                               upload ? "application/octet-stream" : "application/json");
  const auto before = w.Count();
  const api::Response response = w.router.Dispatch(request, [](std::string_view) {});
  FUZZ_CHECK(kStatuses.contains(response.status));
  FUZZ_CHECK(response.status != 500);  // a handler threw or failed inside
  if (response.status >= 400) {
    FUZZ_CHECK(response.body.is_object() && response.body.contains("error"));
    const nlohmann::json& e = response.body["error"];
    FUZZ_CHECK(e.contains("code") && e["code"].is_string() &&
               !e["code"].get<std::string>().empty());
    FUZZ_CHECK(e.contains("message") && e["message"].is_string());
    FUZZ_CHECK(w.Count() == before);
  }
  return 0;
}
