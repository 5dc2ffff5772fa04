#include "machine_runner.h"

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <future>
#include <mutex>
#include <thread>

#include <fmt/format.h>

#include "fdm/common/atomic_file.h"
#include "fdm/common/input_file.h"
#include "fdm/hwlink/commands.h"
#include "fdm/hwlink/program_file.h"
#include "fdm/hwlink/serial_transport.h"
#include "fdm/pipeline/report.h"
#include "session_slot.h"
#include "state_paths.h"
#include "stream_plan.h"

namespace fdm::fdmd {
namespace {

using hwlink::HostEvent;
using hwlink::TimePoint;
using jobstore::JobId;
using jobstore::JobState;
using Clock = std::chrono::steady_clock;

// Commands submitted ahead of the machine's report of what it executed. The machine's buffer is
// far smaller; this keeps the line full while a pause still lands within a z step or two.
constexpr uint64_t kSubmitAhead = 512;
constexpr auto kPollInterval = std::chrono::seconds(1);
constexpr auto kCheckpointInterval = std::chrono::seconds(5);
constexpr auto kProgressInterval = std::chrono::milliseconds(500);
constexpr auto kControlTimeout = std::chrono::seconds(5);

hwlink::HostConfig HostConfigFor(const daemon::MachineConfig& m, uint32_t nonce) {
  hwlink::HostConfig c;
  c.nonce = nonce;
  c.heartbeat_interval = m.link.heartbeat;
  c.link_timeout = m.link.link_timeout;
  c.rto_initial = m.link.retransmit_initial;
  c.max_frames_in_flight = m.link.window_frames;
  return c;
}

// A build on the machine: its program, the plan of what is streamed, and how far it got.
struct Build {
  JobId id = 0;
  hwlink::ProgramFile program;
  std::vector<hwlink::Command> commands;
  StreamPlan plan;
  uint64_t submitted = 0;            // stream positions handed to the session
  uint64_t executed = 0;             // stream positions the machine reported executed
  std::optional<uint64_t> pause_at;  // submission stops here (a Z_STEP), then the job pauses
  bool paused = false;
  bool fault_hold = false;          // paused by a machine fault: resuming sends RESUME
  bool cancelling = false;          // an abort is on its way
  bool awaiting_handshake = false;  // recovery: the machine's account decides
  uint32_t recorded_step = UINT32_MAX;
  Clock::time_point recorded_at{};
  Clock::time_point started = Clock::now();
  Clock::time_point progress_at{};
};

Result<Build> LoadBuild(const std::string& state, JobId id) {
  Build b;
  b.id = id;
  FDM_ASSIGN_OR_RETURN(b.program, hwlink::ReadProgramFile(ProgramPath(state, id)));
  FDM_ASSIGN_OR_RETURN(b.commands, hwlink::DecodeCommands(b.program.commands));
  if (b.commands.size() != b.program.command_count) {
    return Status::DataError(fmt::format("{}: holds {} commands, its header says {}",
                                         ProgramPath(state, id), b.commands.size(),
                                         b.program.command_count));
  }
  return b;
}

}  // namespace

struct MachineRunner::Impl {
  RunnerOptions options;
  const daemon::MachineConfig& machine;
  jobstore::JobStore store;
  uint32_t nonce = 1;

  // ---- The link. `transport` is set once by the thread that opens the device, under start_mu.
  std::mutex start_mu;
  std::condition_variable start_cv;
  bool stopping = false;
  std::unique_ptr<SessionSlot> slot;
  std::unique_ptr<hwlink::SerialTransport> transport;
  std::thread opener;

  // ---- Used on the I/O thread only (or under start_mu before the transport exists).
  std::optional<Build> build;
  bool poll_due = true;
  Clock::time_point next_poll{};
  std::string link = "connecting";
  std::string activity = "idle";
  std::string last_error;

  // ---- What State() and Progress() read.
  mutable std::mutex snap_mu;
  routes::MachineState snap;
  std::optional<routes::JobProgress> snap_progress;

  Impl(RunnerOptions o, jobstore::JobStore s)
      : options(std::move(o)), machine(*options.machine), store(std::move(s)) {
    nonce = static_cast<uint32_t>(Clock::now().time_since_epoch().count()) | 1u;
    snap.name = machine.name;
    snap.device = machine.device;
    snap.link = "connecting";
    snap.activity = "idle";
  }

  hwlink::HostSession& session() { return slot->session(); }
  JobEvents& events() { return *options.events; }
  const std::string& state_dir() const { return options.state_directory; }

  // ---------------------------------------------------------------------------------------------
  // Opening the device.

  // Decides the first session: a build interrupted by fdmd's end resumes from the machine's
  // account if the machine still holds its program.
  hwlink::HostConfig FirstSession() {
    hwlink::HostConfig config = HostConfigFor(machine, nonce++);
    Result<jobstore::NextRunnable> next = store.Next(machine.name, false);
    if (!next || !next->busy_with) return config;
    Result<jobstore::JobDetail> job = store.Show(*next->busy_with);
    if (!job || job->job.state != JobState::kInterrupted) return config;
    Result<InputFile> text = InputFile::Read(StreamPlanPath(state_dir(), job->job.id), 64 * 1024);
    if (!text) return config;
    Result<StreamPlan> plan = StreamPlan::Decode(text->bytes());
    Result<Build> b = LoadBuild(state_dir(), job->job.id);
    if (!plan || !b || plan->size() > b->commands.size()) return config;
    b->plan = *plan;
    uint64_t executed = 0;
    if (job->job.checkpoint && job->job.checkpoint->command_index > 0) {
      executed =
          std::min(plan->size(), plan->PositionOf(job->job.checkpoint->command_index - 1) + 1);
    }
    b->executed = b->submitted = executed;
    b->awaiting_handshake = true;
    b->paused = true;  // nothing is submitted until the machine's account is in
    config.start_index = plan->base + executed;
    config.resume_checkpoint = true;
    build = std::move(*b);
    activity = "reconnecting to an interrupted build";
    return config;
  }

  Status TryOpen() {
    hwlink::SerialOptions so;
    so.device = machine.device;
    so.baud = machine.baud;
    so.reconnect_max = machine.link.reconnect_max;
    slot = std::make_unique<SessionSlot>(FirstSession());
    Result<std::unique_ptr<hwlink::SerialTransport>> t =
        hwlink::SerialTransport::Start(so, *slot, [this](TimePoint now) { OnHook(now); });
    if (!t) {
      build.reset();
      return t.error();
    }
    transport = std::move(*t);
    return Status::Ok();
  }

  void OpenInBackground() {
    opener = std::thread([this] {
      auto wait = std::chrono::milliseconds(100);
      std::unique_lock lock(start_mu);
      while (!stopping) {
        const Status s = TryOpen();
        if (s.ok()) return;
        if (last_error != s.message()) {
          last_error = s.message();
          events().Machine(machine.name, "absent", last_error);
        }
        link = "absent";
        Snapshot();
        start_cv.wait_for(lock, wait, [&] { return stopping; });
        wait = std::min(wait * 2, std::chrono::duration_cast<std::chrono::milliseconds>(
                                      machine.link.reconnect_max));
      }
    });
  }

  // Runs `fn` where the runner's state lives: on the I/O thread, or here while there is none.
  Status OnLoop(std::function<Status()> fn) {
    std::unique_lock lock(start_mu);
    if (!transport) return fn();
    auto promise = std::make_shared<std::promise<Status>>();
    std::future<Status> result = promise->get_future();
    transport->Post([fn = std::move(fn), promise] { promise->set_value(fn()); });
    lock.unlock();
    if (result.wait_for(kControlTimeout) != std::future_status::ready) {
      return Status::Unavailable(fmt::format("machine '{}' did not answer within {} s",
                                             machine.name, kControlTimeout.count()));
    }
    return result.get();
  }

  // ---------------------------------------------------------------------------------------------
  // The loop, after every burst of the transport's work.

  void OnHook(TimePoint now) {
    for (HostEvent& e : session().TakeEvents()) OnEvent(e, now);
    if (build) Advance();
    if (!build && session().state() == hwlink::HostState::kConnected &&
        (poll_due || Clock::now() >= next_poll)) {
      poll_due = false;
      next_poll = Clock::now() + kPollInterval;
      StartNext();
    }
    Snapshot();
  }

  void OnEvent(const HostEvent& e, TimePoint now) {
    switch (e.kind) {
      case HostEvent::Kind::kConnected:
        SetLink("connected", "");
        if (build && build->awaiting_handshake) ResumeRecovered();
        break;
      case HostEvent::Kind::kLinkLost:
        SetLink("lost", e.message);
        break;
      case HostEvent::Kind::kRefused:
        SetLink("refused", e.message);
        if (build) Interrupt("the machine refused the link: " + e.message);
        break;
      case HostEvent::Kind::kFailed:
        SetLink("failed", e.message);
        if (build) {
          Interrupt(
              "the machine's state cannot be reconciled with the build (it lost power or "
              "was reset?): " +
              e.message);
        }
        // A new session shakes hands afresh; the machine's numbering is its own again.
        slot->Replace(HostConfigFor(machine, nonce++), now);
        break;
      case HostEvent::Kind::kProgress:
        OnProgress(e.exec_next);
        break;
      case HostEvent::Kind::kFault:
        OnFault(e);
        break;
      case HostEvent::Kind::kAborted:
        if (build && build->cancelling) {
          const JobId id = build->id;
          Checkpoint(true);
          (void)events().Transition(store, id, JobState::kCancelled,
                                    "cancelled by the operator; the machine discarded what it "
                                    "had not built");
          EndBuild();
        }
        break;
      case HostEvent::Kind::kUrgentDone:
        break;
    }
  }

  void SetLink(std::string state, const std::string& message) {
    if (!message.empty()) last_error = message;
    if (link == state) return;
    link = std::move(state);
    events().Machine(machine.name, link, message);
  }

  void OnProgress(uint64_t exec_next) {
    if (!build || build->awaiting_handshake) return;
    if (exec_next < build->plan.base) return;  // an earlier program's commands
    build->executed = std::min(exec_next - build->plan.base, build->plan.size());
    Checkpoint(false);
  }

  void OnFault(const HostEvent& e) {
    const std::string what =
        fmt::format("machine fault ({}) at command {}: {}", hwlink::FaultCodeName(e.fault.code),
                    e.fault.index, e.fault.message);
    last_error = what;
    events().Machine(machine.name, link, what);
    if (!build || build->paused || build->cancelling) return;
    build->paused = true;
    build->fault_hold = true;
    build->pause_at.reset();
    Checkpoint(true);
    (void)events().Transition(store, build->id, JobState::kPaused,
                              what + "; resume once it is fixed");
  }

  // Records a checkpoint when the build entered a new z step, or every few seconds.
  void Checkpoint(bool force) {
    Build& b = *build;
    if (b.executed == 0) return;
    const uint64_t index = b.plan.ProgramIndex(b.executed - 1);
    const uint32_t step = ZStepOf(b.program, index);
    const auto now = Clock::now();
    if (force || step != b.recorded_step || now - b.recorded_at >= kCheckpointInterval) {
      if (store.RecordCheckpoint(b.id, index + 1, step).ok()) {
        b.recorded_step = step;
        b.recorded_at = now;
      }
    }
    if (force || now - b.progress_at >= kProgressInterval) {
      b.progress_at = now;
      if (auto p = ProgressOf(b)) events().Progress(*p);
    }
  }

  std::optional<routes::JobProgress> ProgressOf(const Build& b) const {
    routes::JobProgress p;
    p.job = b.id;
    p.machine = machine.name;
    p.commands_executed = b.executed;
    p.commands_total = b.plan.size();
    p.z_steps = static_cast<uint32_t>(b.program.layers.size());
    const uint64_t index = b.executed == 0 ? 0 : b.plan.ProgramIndex(b.executed - 1);
    p.z_step = ZStepOf(b.program, index);
    p.elapsed_s = std::chrono::duration<double>(Clock::now() - b.started).count();
    // The estimate from the layer index: the start of this step, and this step's share of it.
    const auto& layers = b.program.layers;
    const double total_ms = static_cast<double>(b.program.header.totals.estimated_ms);
    double at_ms = 0.0;
    if (!layers.empty() && index >= layers.front().command) {
      const auto& l = layers[p.z_step];
      const bool last = p.z_step + 1 >= layers.size();
      const double end_ms = last ? total_ms : static_cast<double>(layers[p.z_step + 1].start_ms);
      const uint64_t end_cmd = last ? b.program.command_count : layers[p.z_step + 1].command;
      const double share = end_cmd > l.command
                               ? static_cast<double>(index - l.command) / (end_cmd - l.command)
                               : 0.0;
      at_ms = l.start_ms + share * (end_ms - l.start_ms);
    }
    p.remaining_s = b.executed >= b.plan.size() ? 0.0 : std::max(0.0, total_ms - at_ms) / 1000.0;
    const int64_t now_ms = std::chrono::duration_cast<std::chrono::milliseconds>(
                               std::chrono::system_clock::now().time_since_epoch())
                               .count();
    p.finish_by_unix_ms = now_ms + static_cast<int64_t>(p.remaining_s * 1000.0);
    return p;
  }

  // Submits what the machine can take, and finishes a pause or the build.
  void Advance() {
    Build& b = *build;
    if (b.awaiting_handshake) return;
    if (!b.paused && !b.cancelling) {
      const uint64_t stop = b.pause_at.value_or(b.plan.size());
      while (b.submitted < stop && b.submitted < b.executed + kSubmitAhead) {
        Result<uint64_t> index = session().Submit(b.commands[b.plan.ProgramIndex(b.submitted)]);
        if (!index) break;  // an abort in progress or a failed session: the events say what
        ++b.submitted;
      }
    }
    if (b.pause_at && !b.paused && b.executed >= *b.pause_at && b.executed < b.plan.size()) {
      b.paused = true;
      b.pause_at.reset();
      Checkpoint(true);
      const uint32_t step = ZStepOf(b.program, b.plan.ProgramIndex(b.executed));
      (void)events().Transition(
          store, b.id, JobState::kPaused,
          fmt::format("paused before z step {} of {}", step + 1, b.program.layers.size()));
    }
    if (b.executed >= b.plan.size() && !b.cancelling) {
      Checkpoint(true);
      const double s = std::chrono::duration<double>(Clock::now() - b.started).count();
      (void)events().Transition(
          store, b.id, JobState::kDone,
          fmt::format("built: {} commands in {}", b.plan.size(), pipeline::FormatDuration(s)));
      EndBuild();
    }
  }

  void EndBuild() {
    build.reset();
    poll_due = true;
    activity = "idle";
  }

  void Interrupt(const std::string& why) {
    if (build->cancelling) {
      (void)events().Transition(store, build->id, JobState::kCancelled,
                                "cancelled by the operator; " + why);
    } else if (!build->awaiting_handshake) {
      Checkpoint(true);
      (void)events().Transition(store, build->id, JobState::kInterrupted, why);
    } else {
      events().Machine(machine.name, link,
                       fmt::format("job {} stays interrupted: {}", build->id, why));
    }
    EndBuild();
  }

  // Writes the stream plan with the session's numbering, then streams from `from`.
  Status Stream(Build& b, StreamPlan plan, uint64_t from) {
    plan.base = session().next_index() - from;
    FDM_RETURN_IF_ERROR(WriteFileAtomically(StreamPlanPath(state_dir(), b.id), plan.Encode()));
    b.plan = std::move(plan);
    b.submitted = b.executed = from;
    b.paused = b.fault_hold = false;
    b.pause_at.reset();
    b.started = Clock::now();
    return Status::Ok();
  }

  void StartNext() {
    Result<jobstore::NextRunnable> next = store.Next(machine.name, options.require_plate_clear);
    if (!next) {
      last_error = next.error().message();
      return;
    }
    if (next->busy_with) {
      activity = "holding job " + std::to_string(*next->busy_with);
      return;
    }
    if (!next->job) {
      activity = next->waiting_for_plate ? "waiting for the plate to be confirmed clear"
                 : next->wake_at_unix_ms ? "waiting for a job's start time"
                                         : "idle";
      return;
    }
    const JobId id = next->job->id;
    Result<Build> b = LoadBuild(state_dir(), id);
    if (!b) {
      (void)events().Transition(
          store, id, JobState::kQueued,
          "its program cannot be read (" + b.error().message() + "); it is sliced again");
      return;
    }
    if (Status s = Stream(*b, StreamPlan::Whole(b->program), 0); !s.ok()) {
      last_error = s.message();
      return;
    }
    if (!events()
             .Transition(store, id, JobState::kPrinting,
                         fmt::format("streaming to {}", machine.name))
             .ok()) {
      return;  // cancelled meanwhile
    }
    build = std::move(*b);
    activity = "printing";
    Advance();
  }

  // The handshake of a recovered build is done and consistent: the machine kept the program.
  void ResumeRecovered() {
    Build& b = *build;
    b.awaiting_handshake = false;
    b.paused = false;
    const uint64_t machine_exec = session().exec_next();
    if (machine_exec > b.plan.base) {
      b.executed = std::min(machine_exec - b.plan.base, b.plan.size());
    }
    b.started = Clock::now();
    const std::string why = fmt::format(
        "fdmd restarted: the machine kept its program and has executed {} of {} commands; "
        "streaming goes on",
        b.executed, b.plan.size());
    if (!events().Transition(store, b.id, JobState::kPrinting, why).ok()) {
      EndBuild();
      return;
    }
    activity = "printing";
    Checkpoint(true);
  }

  // ---------------------------------------------------------------------------------------------
  // Operations (on the loop).

  Status Pause(JobId id) {
    if (!build || build->id != id || build->awaiting_handshake) return NotOurs(id, "paused");
    Build& b = *build;
    if (b.paused || b.pause_at) return Status::Ok();  // already paused or pausing
    if (b.cancelling)
      return Status::FailedPrecondition(fmt::format("job {} is being cancelled", id));
    // The next Z_STEP not yet submitted is the safe point.
    uint64_t at = b.submitted;
    while (at < b.plan.size() &&
           !std::holds_alternative<hwlink::ZStep>(b.commands[b.plan.ProgramIndex(at)])) {
      ++at;
    }
    b.pause_at = at;
    activity = "pausing";
    Advance();
    return Status::Ok();
  }

  Status Resume(JobId id) {
    if (build && build->id == id && !build->awaiting_handshake) {
      Build& b = *build;
      if (b.cancelling)
        return Status::FailedPrecondition(fmt::format("job {} is being cancelled", id));
      if (!b.paused) {
        b.pause_at.reset();  // a pause asked for and not reached yet is called off
        return Status::Ok();
      }
      if (b.fault_hold) {
        FDM_RETURN_IF_ERROR(session().SendUrgent(hwlink::UrgentOp::kResume));
      }
      b.paused = b.fault_hold = false;
      FDM_RETURN_IF_ERROR(events().Transition(store, id, JobState::kPrinting, "resumed"));
      activity = "printing";
      Advance();
      return Status::Ok();
    }
    FDM_ASSIGN_OR_RETURN(jobstore::JobDetail job, store.Show(id));
    if (job.job.machine != machine.name) return Status::NotFound("not this machine's job");
    if (job.job.state != JobState::kInterrupted && job.job.state != JobState::kPaused) {
      return Status::FailedPrecondition(
          fmt::format("job {} is {}: only a paused or interrupted job can be resumed", id,
                      jobstore::JobStateName(job.job.state)));
    }
    if (build) {
      return Status::FailedPrecondition(
          fmt::format("machine '{}' is busy with job {}", machine.name, build->id));
    }
    if (session().state() != hwlink::HostState::kConnected) {
      return Status::Unavailable(fmt::format("machine '{}' is not connected ({}{}{})", machine.name,
                                             link, last_error.empty() ? "" : ": ", last_error));
    }
    FDM_ASSIGN_OR_RETURN(Build b, LoadBuild(state_dir(), id));
    const uint64_t executed = job.job.checkpoint ? job.job.checkpoint->command_index : 0;
    // A job paused before fdmd stopped: if the machine's numbering goes on where the build
    // paused, the machine kept its state, and the build goes on from there.
    if (job.job.state == JobState::kPaused) {
      Result<InputFile> text = InputFile::Read(StreamPlanPath(state_dir(), id), 64 * 1024);
      Result<StreamPlan> plan =
          text ? StreamPlan::Decode(text->bytes()) : Result<StreamPlan>(text.error());
      if (plan && executed > 0 && plan->size() <= b.commands.size()) {
        const uint64_t at = std::min(plan->size(), plan->PositionOf(executed - 1) + 1);
        if (session().next_index() == plan->base + at) {
          FDM_RETURN_IF_ERROR(Stream(b, *plan, at));
          FDM_RETURN_IF_ERROR(
              events().Transition(store, id, JobState::kPrinting,
                                  fmt::format("resumed at command {} of {}", at, b.plan.size())));
          build = std::move(b);
          activity = "printing";
          Advance();
          return Status::Ok();
        }
      }
    }
    // The machine lost the build's state: build again from the first z step not completed,
    // after the program's homing and heating.
    const size_t step = FirstIncompleteStep(b.program, executed);
    StreamPlan plan = step < b.program.layers.size() ? StreamPlan::FromStep(b.program, step)
                                                     : StreamPlan::Whole(b.program);
    FDM_RETURN_IF_ERROR(Stream(b, std::move(plan), 0));
    FDM_RETURN_IF_ERROR(events().Transition(
        store, id, JobState::kPrinting,
        fmt::format("resumed by the operator from z step {} of {}, after homing and heating",
                    step + 1, b.program.layers.size())));
    build = std::move(b);
    activity = "printing";
    Advance();
    return Status::Ok();
  }

  Status Cancel(JobId id) {
    if (build && build->id == id && !build->awaiting_handshake) {
      Build& b = *build;
      if (b.cancelling) return Status::Ok();
      if (session().state() == hwlink::HostState::kConnected &&
          session().SendUrgent(hwlink::UrgentOp::kAbort).ok()) {
        b.cancelling = true;
        activity = "cancelling";
        return Status::Ok();
      }
      // No link to abort through: the machine holds nothing more than it was sent.
    }
    FDM_RETURN_IF_ERROR(
        events().Transition(store, id, JobState::kCancelled, "cancelled by the operator"));
    if (build && build->id == id) EndBuild();
    return Status::Ok();
  }

  Status NotOurs(JobId id, std::string_view verb) {
    FDM_ASSIGN_OR_RETURN(jobstore::JobDetail job, store.Show(id));
    if (job.job.machine != machine.name) return Status::NotFound("not this machine's job");
    return Status::FailedPrecondition(fmt::format("job {} is {}: only a printing job can be {}", id,
                                                  jobstore::JobStateName(job.job.state), verb));
  }

  void Snapshot() {
    routes::MachineState s;
    s.name = machine.name;
    s.device = machine.device;
    s.link = link;
    s.activity = activity;
    s.last_error = last_error;
    if (build) s.job = build->id;
    if (slot) {
      const hwlink::LinkStats st = session().stats();
      s.link_stats = {{"bytes_tx", double(st.bytes_tx)},
                      {"bytes_rx", double(st.bytes_rx)},
                      {"frames_tx", double(st.frames_tx)},
                      {"frames_rx", double(st.frames_rx)},
                      {"commands_tx", double(st.commands_tx)},
                      {"retransmitted_frames", double(st.retransmitted_frames)},
                      {"timeouts", double(st.timeouts)},
                      {"crc_errors", double(st.crc_errors)},
                      {"naks_rx", double(st.naks_rx)},
                      {"link_losses", double(st.link_losses)},
                      {"handshakes", double(st.handshakes)},
                      {"srtt_ms", std::chrono::duration<double, std::milli>(st.srtt).count()},
                      {"exec_next", double(session().exec_next())},
                      {"credits", double(st.credits)}};
    }
    std::optional<routes::JobProgress> p;
    if (build && !build->awaiting_handshake) p = ProgressOf(*build);
    std::lock_guard lock(snap_mu);
    snap = std::move(s);
    snap_progress = std::move(p);
  }
};

Result<std::unique_ptr<MachineRunner>> MachineRunner::Start(RunnerOptions options) {
  FDM_ASSIGN_OR_RETURN(jobstore::JobStore store,
                       jobstore::JobStore::Open(options.state_directory, options.store));
  auto impl = std::make_unique<Impl>(std::move(options), std::move(store));
  impl->OpenInBackground();
  return std::unique_ptr<MachineRunner>(new MachineRunner(std::move(impl)));
}

MachineRunner::MachineRunner(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
MachineRunner::~MachineRunner() { Stop(); }

void MachineRunner::Wake() {
  (void)impl_->OnLoop([this] {
    impl_->poll_due = true;
    return Status::Ok();
  });
}

Status MachineRunner::Pause(jobstore::JobId id) {
  return impl_->OnLoop([this, id] { return impl_->Pause(id); });
}
Status MachineRunner::Resume(jobstore::JobId id) {
  return impl_->OnLoop([this, id] { return impl_->Resume(id); });
}
Status MachineRunner::Cancel(jobstore::JobId id) {
  return impl_->OnLoop([this, id] { return impl_->Cancel(id); });
}

routes::MachineState MachineRunner::State() const {
  std::lock_guard lock(impl_->snap_mu);
  return impl_->snap;
}

std::optional<routes::JobProgress> MachineRunner::Progress(jobstore::JobId id) const {
  std::lock_guard lock(impl_->snap_mu);
  if (impl_->snap_progress && impl_->snap_progress->job == id) return impl_->snap_progress;
  return std::nullopt;
}

void MachineRunner::PauseForShutdown() {
  (void)impl_->OnLoop([this] {
    Impl& i = *impl_;
    if (i.build && !i.build->paused && !i.build->awaiting_handshake && !i.build->cancelling) {
      (void)i.Pause(i.build->id);
    }
    return Status::Ok();
  });
}

bool MachineRunner::Paused() {
  bool done = false;
  (void)impl_->OnLoop([&] {
    done = !impl_->build || impl_->build->paused || impl_->build->awaiting_handshake;
    return Status::Ok();
  });
  return done;
}

void MachineRunner::Stop() {
  {
    std::lock_guard lock(impl_->start_mu);
    impl_->stopping = true;
  }
  impl_->start_cv.notify_all();
  if (impl_->opener.joinable()) impl_->opener.join();
  std::unique_ptr<hwlink::SerialTransport> t;
  {
    std::lock_guard lock(impl_->start_mu);
    t = std::move(impl_->transport);
  }
  if (t) t->Stop();
}

}  // namespace fdm::fdmd
