#include "daemon.h"

#include <thread>

#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/io_context.hpp>

#include <fmt/format.h>

#include "fdm/calibdb/database.h"
#include "fdm/calibdb/defaults.h"
#include "fdm/hwlink/program_file.h"
#include "state_paths.h"

namespace fdm::fdmd {

using jobstore::JobState;

struct Daemon::LinkLoop {
  boost::asio::io_context io;
  boost::asio::executor_work_guard<boost::asio::io_context::executor_type> work =
      boost::asio::make_work_guard(io);
  std::thread thread{[this] { io.run(); }};
  ~LinkLoop() {
    work.reset();
    io.stop();
    thread.join();
  }
};

Result<pipeline::CalibratedProfile> LoadProfile(const std::string& calibration_db,
                                                const std::string& name) {
  if (calibration_db.empty()) {
    if (name != calibdb::kDefaultProfileName) {
      return Status::NotFound(fmt::format(
          "profile '{}': no calibration_db is configured, and the built-in defaults know only "
          "'{}'",
          name, calibdb::kDefaultProfileName));
    }
    return pipeline::DefaultCalibratedProfile();
  }
  calibdb::OpenOptions open;
  open.mode = calibdb::OpenMode::kReadOnly;
  Result<calibdb::CalibrationDb> db = calibdb::CalibrationDb::Open(calibration_db, open);
  if (!db) return db.error().WithContext(calibration_db);
  Result<pipeline::CalibratedProfile> p = pipeline::LoadCalibratedProfile(*db, name);
  if (!p) return p.error().WithContext(calibration_db);
  return p;
}

Daemon::Daemon(const daemon::Config& config, std::shared_ptr<api::EventTopic> topic)
    : config_(config), events_(std::move(topic)), recorder_(config_.calibration_db) {}

Result<std::unique_ptr<Daemon>> Daemon::Start(const daemon::Config& config,
                                              std::shared_ptr<api::EventTopic> topic,
                                              DaemonOptions options) {
  std::unique_ptr<Daemon> d(new Daemon(config, std::move(topic)));
  for (const daemon::MachineConfig& m : d->config_.machines) {
    if (d->profiles_.contains(m.profile)) continue;
    Result<pipeline::CalibratedProfile> p = LoadProfile(d->config_.calibration_db, m.profile);
    if (!p) return p.error().WithContext(fmt::format("machine '{}'", m.name));
    d->profiles_.emplace(m.profile, std::move(*p));
  }
  FDM_ASSIGN_OR_RETURN(jobstore::JobStore store,
                       jobstore::JobStore::Open(d->config_.state_directory, options.store));
  FDM_ASSIGN_OR_RETURN(const std::vector<jobstore::RecoveredJob> recovered,
                       store.RecoverAfterRestart(kDaemonActor));
  for (const jobstore::RecoveredJob& r : recovered) {
    if (options.log) {
      options.log(fmt::format("job {}: {} -> {} (fdmd was not stopped cleanly)", r.id,
                              jobstore::JobStateName(r.from), jobstore::JobStateName(r.to)));
    }
  }
  d->store_.emplace(std::move(store));

  SlicingOptions so;
  so.config = &d->config_;
  for (const auto& [name, p] : d->profiles_) so.profiles.emplace(name, &p);
  so.events = &d->events_;
  so.store = options.store;
  so.threads = options.slicing_threads;
  Daemon* raw = d.get();
  so.on_ready = [raw](jobstore::JobId) {
    for (auto& [name, r] : raw->runners_) r->Wake();
  };
  d->links_ = std::make_unique<LinkLoop>();
  for (const daemon::MachineConfig& m : d->config_.machines) {
    RunnerOptions ro;
    ro.io = &d->links_->io;
    ro.machine = &m;
    ro.state_directory = d->config_.state_directory;
    ro.require_plate_clear = d->config_.queue.require_plate_clear;
    ro.plate_sensor_opens_gate = d->config_.queue.plate_sensor_confirms_clear;
    ro.measurements = &d->recorder_;
    ro.events = &d->events_;
    ro.store = options.store;
    ro.head_speed_mm_s = d->profiles_.at(m.profile).flow->HeadSpeedMmPerS();
    FDM_ASSIGN_OR_RETURN(std::unique_ptr<MachineRunner> r, MachineRunner::Start(std::move(ro)));
    d->runners_.emplace(m.name, std::move(r));
  }
  FDM_ASSIGN_OR_RETURN(d->worker_, SlicingWorker::Start(std::move(so)));
  d->worker_->Wake();
  return d;
}

Daemon::~Daemon() {
  if (worker_) worker_->Stop();
  for (auto& [name, r] : runners_) r->Stop();
  runners_.clear();
  links_.reset();  // after the runners: their transports are on it
}

void Daemon::Wake() {
  if (worker_) worker_->Wake();
  for (auto& [name, r] : runners_) r->Wake();
}

MachineRunner* Daemon::RunnerOf(routes::JobId id, Status& status) {
  std::lock_guard lock(store_mu_);
  Result<jobstore::JobDetail> job = store_->Show(id);
  if (!job) {
    status = job.error();
    return nullptr;
  }
  auto it = runners_.find(job->job.machine);
  if (it == runners_.end()) {
    status = Status::NotFound(
        fmt::format("job {}: machine '{}' is not configured", id, job->job.machine));
    return nullptr;
  }
  return it->second.get();
}

Status Daemon::Pause(routes::JobId id, std::string_view actor) {
  Status s;
  MachineRunner* r = RunnerOf(id, s);
  if (!r) return s;
  return r->Pause(id, actor);
}

Status Daemon::Resume(routes::JobId id, std::string_view actor) {
  Status s;
  MachineRunner* r = RunnerOf(id, s);
  if (!r) return s;
  return r->Resume(id, actor);
}

Status Daemon::Cancel(routes::JobId id, std::string_view actor) {
  if (worker_ && worker_->Cancel(id)) return Status::Ok();
  Status s;
  MachineRunner* r = RunnerOf(id, s);
  if (r) return r->Cancel(id, actor);
  if (s.code() != StatusCode::kNotFound || !store_) return s;
  // A job of a machine no longer configured: nothing runs it.
  std::lock_guard lock(store_mu_);
  return events_.Transition(*store_, id, JobState::kCancelled, "cancelled by the operator", actor);
}

Result<routes::DriveResult> Daemon::Drive(const std::string& name,
                                          const routes::DriveRequest& request) {
  auto it = runners_.find(name);
  if (it == runners_.end()) {
    std::string known;
    for (const auto& [n, r] : runners_) known += (known.empty() ? "" : ", ") + n;
    return Status::NotFound(fmt::format("no machine named '{}' (configured: {})", name, known));
  }
  return it->second->Drive(request);
}

std::vector<routes::MachineState> Daemon::Machines() {
  std::vector<routes::MachineState> out;
  for (const daemon::MachineConfig& m : config_.machines) {
    routes::MachineState s = runners_.at(m.name)->State();
    std::lock_guard lock(store_mu_);
    if (Result<bool> clear = store_->PlateClear(m.name)) s.plate_clear = *clear;
    out.push_back(std::move(s));
  }
  return out;
}

std::optional<routes::JobProgress> Daemon::Progress(routes::JobId id) {
  for (auto& [name, r] : runners_) {
    if (auto p = r->Progress(id)) return p;
  }
  return std::nullopt;
}

void Daemon::SetQueuePolicy(const daemon::QueuePolicy& policy) {
  for (auto& [name, r] : runners_) {
    r->SetPlateSensorOpensGate(policy.plate_sensor_confirms_clear);
    r->SetRequirePlateClear(policy.require_plate_clear);
  }
}

bool Daemon::Responsive() {
  for (auto& [name, r] : runners_) {
    if (!r->Responsive()) return false;
  }
  return true;
}

std::optional<double> Daemon::EstimatedBuildSeconds(routes::JobId id) {
  const std::string path = ProgramPath(config_.state_directory, id);
  std::error_code ec;
  const std::filesystem::file_time_type written = std::filesystem::last_write_time(path, ec);
  if (ec) return std::nullopt;  // not sliced (yet, or any more)
  {
    std::lock_guard lock(estimates_mu_);
    if (auto it = estimates_.find(id); it != estimates_.end() && it->second.written == written) {
      return it->second.seconds;
    }
  }
  Result<hwlink::ProgramFile> program = hwlink::ReadProgramFile(path);
  if (!program) return std::nullopt;
  const double s = program->header.totals.estimated_ms / 1000.0;
  std::lock_guard lock(estimates_mu_);
  estimates_[id] = {written, s};
  return s;
}

bool Daemon::Shutdown(std::chrono::milliseconds timeout) {
  if (worker_) worker_->Stop();
  for (auto& [name, r] : runners_) r->PauseForShutdown();
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  bool all = false;
  while (!all) {
    all = true;
    for (auto& [name, r] : runners_) all = r->Paused() && all;
    if (all || std::chrono::steady_clock::now() >= deadline) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  for (auto& [name, r] : runners_) r->Stop();
  return all;
}

}  // namespace fdm::fdmd
