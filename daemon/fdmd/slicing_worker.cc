#include "slicing_worker.h"

#include <chrono>
#include <filesystem>

#include <fmt/format.h>

#include "fdm/pipeline/pipeline.h"
#include "fdm/pipeline/report.h"
#include "fdm/slicer/slicing_parameters.h"
#include "state_paths.h"

namespace fdm::fdmd {
namespace {

using jobstore::JobState;

// The store bounds a reason; a summary past it says how much was left out.
std::string Bounded(std::string text) {
  constexpr size_t kLimit = jobstore::kMaxReasonBytes - 40;
  if (text.size() <= kLimit) return text;
  size_t cut = kLimit;
  while (cut > 0 && (static_cast<unsigned char>(text[cut]) & 0xC0) == 0x80) --cut;  // UTF-8
  const size_t left = text.size() - cut;
  text.resize(cut);
  return text + fmt::format(" ... ({} more bytes)", left);
}

}  // namespace

Result<std::unique_ptr<SlicingWorker>> SlicingWorker::Start(SlicingOptions options) {
  FDM_ASSIGN_OR_RETURN(jobstore::JobStore store,
                       jobstore::JobStore::Open(options.config->state_directory, options.store));
  std::error_code ec;
  std::filesystem::create_directories(ProgramsDirectory(options.config->state_directory), ec);
  if (ec) {
    return Status::IoError(
        fmt::format("{}: {}", ProgramsDirectory(options.config->state_directory), ec.message()));
  }
  std::unique_ptr<SlicingWorker> w(new SlicingWorker(std::move(options), std::move(store)));
  w->thread_ = std::thread([raw = w.get()] { raw->Run(); });
  return w;
}

SlicingWorker::SlicingWorker(SlicingOptions options, jobstore::JobStore store)
    : options_(std::move(options)), store_(std::move(store)) {}

SlicingWorker::~SlicingWorker() { Stop(); }

void SlicingWorker::Wake() {
  {
    std::lock_guard lock(mu_);
    woken_ = true;
  }
  cv_.notify_all();
}

bool SlicingWorker::Cancel(jobstore::JobId id) {
  std::lock_guard lock(mu_);
  if (current_ != id) return false;
  cancel_current_ = true;
  if (token_) token_->Cancel();
  return true;
}

void SlicingWorker::Stop() {
  {
    std::lock_guard lock(mu_);
    stop_ = true;
    if (token_) token_->Cancel();
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void SlicingWorker::Run() {
  for (;;) {
    {
      std::unique_lock lock(mu_);
      cv_.wait_for(lock, std::chrono::seconds(2), [&] { return stop_ || woken_; });
      if (stop_) return;
      woken_ = false;
    }
    // Every queued job, one after another, until none is left.
    for (;;) {
      jobstore::ListQuery query;
      query.states = {JobState::kQueued};
      query.limit = jobstore::kMaxListLimit;
      Result<jobstore::ListPage> page = store_.List(query);
      if (!page || page->jobs.empty()) break;
      // Newest first: the last of the highest priority is the oldest.
      const jobstore::JobRecord* pick = nullptr;
      for (const jobstore::JobRecord& j : page->jobs) {
        if (!pick || j.priority >= pick->priority) pick = &j;
      }
      SliceOne(*pick);
      std::lock_guard lock(mu_);
      if (stop_) return;
    }
  }
}

void SlicingWorker::SliceOne(const jobstore::JobRecord& job) {
  JobEvents& events = *options_.events;
  if (!events.Transition(store_, job.id, JobState::kSlicing, "").ok()) return;  // changed meanwhile
  pipeline::CancelToken cancel;
  {
    std::lock_guard lock(mu_);
    current_ = job.id;
    cancel_current_ = false;
    token_ = &cancel;
    if (stop_) cancel.Cancel();
  }
  std::string summary;
  const Status status = Slice(job, cancel, summary);
  bool cancelled_by_operator;
  {
    std::lock_guard lock(mu_);
    cancelled_by_operator = cancel_current_;
    current_.reset();
    token_ = nullptr;
  }
  if (status.ok()) {
    if (events.Transition(store_, job.id, JobState::kReady, Bounded(summary)).ok() &&
        options_.on_ready) {
      options_.on_ready(job.id);
    }
    return;
  }
  std::filesystem::remove(ProgramPath(options_.config->state_directory, job.id));
  if (status.code() == StatusCode::kCancelled) {
    if (cancelled_by_operator) {
      (void)events.Transition(store_, job.id, JobState::kCancelled, "cancelled while slicing");
    } else {
      (void)events.Transition(store_, job.id, JobState::kQueued,
                              "fdmd stopped while slicing; it is sliced again when fdmd starts");
    }
    return;
  }
  (void)events.Transition(store_, job.id, JobState::kFailed,
                          Bounded("slicing failed: " + status.message()));
}

Status SlicingWorker::Slice(const jobstore::JobRecord& record, const pipeline::CancelToken& cancel,
                            std::string& summary) {
  const daemon::Config& config = *options_.config;
  const daemon::MachineConfig* machine = config.FindMachine(record.machine);
  if (!machine) {
    return Status::FailedPrecondition(
        fmt::format("machine '{}' is not in the configuration any more", record.machine));
  }
  auto profile = options_.profiles.find(machine->profile);
  if (profile == options_.profiles.end() || !profile->second) {
    return Status::FailedPrecondition(
        fmt::format("machine '{}': profile '{}' is not loaded", record.machine, machine->profile));
  }
  FDM_ASSIGN_OR_RETURN(jobstore::JobDetail detail, store_.Show(record.id));

  pipeline::Job job;
  for (const jobstore::JobPart& p : detail.parts) {
    pipeline::JobPart part;
    part.name = p.name;
    part.path = store_.parts().PathOf(p.hash);
    if (p.corner_mm)
      part.corner_mm = mesh::Vec3{(*p.corner_mm)[0], (*p.corner_mm)[1], (*p.corner_mm)[2]};
    job.parts.push_back(std::move(part));
  }
  FDM_ASSIGN_OR_RETURN(const slicer::SlicingMethod method,
                       slicer::ParseSlicingMethod(record.method));
  job.methods = {method};
  job.layout.envelope_mm = {machine->envelope_mm[0], machine->envelope_mm[1],
                            machine->envelope_mm[2]};
  job.profile = profile->second->profile;
  job.flow = profile->second->flow.get();
  job.threads = options_.threads;

  JobEvents& events = *options_.events;
  auto last = std::chrono::steady_clock::now() - std::chrono::seconds(1);
  std::vector<std::string> warnings;
  pipeline::RunControl control;
  control.cancel = &cancel;
  control.progress = [&](std::string_view stage, double fraction) {
    const auto now = std::chrono::steady_clock::now();
    if (now - last < std::chrono::milliseconds(250) && fraction < 1.0) return;
    last = now;
    events.Slicing(record.id, stage, fraction);
  };
  control.warning = [&](std::string_view w) { warnings.emplace_back(w); };
  FDM_ASSIGN_OR_RETURN(const pipeline::JobResult result, pipeline::RunJob(job, control));
  if (cancel.cancelled()) return Status::Cancelled("cancelled after slicing");
  const hwlink::ProgramFile& program = result.methods.front().program.program;
  FDM_RETURN_IF_ERROR(
      hwlink::WriteProgramFile(ProgramPath(config.state_directory, record.id), program));
  summary = fmt::format("sliced ({}): {} z steps, {} commands, estimated {}", record.method,
                        program.layers.size(), program.command_count,
                        pipeline::FormatDuration(program.header.totals.estimated_ms / 1000.0));
  if (!warnings.empty()) {
    summary += fmt::format("; {} warning{}: {}", warnings.size(), warnings.size() == 1 ? "" : "s",
                           warnings.front());
  }
  return Status::Ok();
}

}  // namespace fdm::fdmd
