#include "machine_runner.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <filesystem>
#include <future>
#include <mutex>
#include <thread>

#include <fmt/format.h>

#include "fdm/common/atomic_file.h"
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
// Who built on the plate outside a job.
constexpr char kDriveActor[] = "drive";
constexpr auto kLinkStatsInterval = std::chrono::milliseconds(250);
// A runner whose loop has not run for this long is not responsive (the watchdog stops).
constexpr auto kLoopSilence = std::chrono::seconds(10);
// After a calibration block's last command, the longest its last measurements are waited for.
constexpr auto kMeasurementWait = std::chrono::seconds(15);
// ... and the longest, however often the link is lost meanwhile.
constexpr auto kMeasurementWaitLongest = std::chrono::minutes(5);
// At most this many measurements are kept for one calibration block.
constexpr size_t kMaxMeasurements = 100000;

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
  bool drive = false;  // a program run by `drive`, not a job: nothing goes to the store
  hwlink::ProgramFile program;
  std::vector<hwlink::Command> commands;
  StreamPlan plan;
  uint64_t submitted = 0;            // stream positions handed to the session
  uint64_t executed = 0;             // stream positions the machine reported executed
  std::optional<uint64_t> pause_at;  // submission stops here (a Z_STEP), then the job pauses
  bool paused = false;
  bool fault_hold = false;           // paused by a machine fault: resuming sends RESUME
  bool cancelling = false;           // an abort is on its way
  bool awaiting_handshake = false;   // recovery: the machine's account decides
  std::string actor = kDaemonActor;  // who asked for the pause or cancel under way
  uint32_t recorded_step = UINT32_MAX;
  Clock::time_point recorded_at{};
  Clock::time_point started = Clock::now();
  Clock::time_point progress_at{};
  // A drive program with a calibration run: the machine's measurements of its roads.
  std::optional<int64_t> calibration_run;
  std::vector<GaugedRoad> measured;
  size_t reports_lost = 0;
  size_t measurements_dropped = 0;  // beyond kMaxMeasurements
  Clock::time_point collect_started{};
  std::optional<Clock::time_point> collect_until;  // the program is done; reports come in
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
  std::atomic<bool> require_plate_clear;
  std::atomic<bool> plate_sensor_opens_gate;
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
  hwlink::PlateState plate = hwlink::PlateState::kUnknown;
  std::optional<routes::CalibrationRecording> calibration;
  std::vector<std::pair<std::string, double>> link_stats;
  Clock::time_point link_stats_at{};
  // When the loop last ran (steady clock ticks), for Responsive().
  std::atomic<int64_t> last_loop_ns{Clock::now().time_since_epoch().count()};

  // ---- What State() and Progress() read.
  mutable std::mutex snap_mu;
  routes::MachineState snap;
  std::optional<routes::JobProgress> snap_progress;

  Impl(RunnerOptions o, jobstore::JobStore s)
      : options(std::move(o)),
        machine(*options.machine),
        require_plate_clear(options.require_plate_clear),
        plate_sensor_opens_gate(options.plate_sensor_opens_gate),
        store(std::move(s)) {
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
    Result<StreamPlan> plan = StreamPlan::Read(state_dir(), job->job.id);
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
    so.io = options.io;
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

  void MarkLoop() {
    last_loop_ns.store(Clock::now().time_since_epoch().count(), std::memory_order_relaxed);
  }

  void OnHook(TimePoint now) {
    MarkLoop();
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
        // A machine that does not report its plate (below 1.2) has no sensor to believe.
        if (session().machine().minor < 2) plate = hwlink::PlateState::kUnknown;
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
        // A new session shakes hands afresh; the machine's numbering is its own again, and its
        // plate is what it reports next.
        slot->Replace(HostConfigFor(machine, nonce++), now);
        plate = hwlink::PlateState::kUnknown;
        break;
      case HostEvent::Kind::kProgress:
        OnProgress(e.exec_next);
        break;
      case HostEvent::Kind::kFault:
        OnFault(e);
        break;
      case HostEvent::Kind::kAborted:
        if (build && build->drive) {
          EndBuild();
        } else if (build && build->cancelling) {
          const JobId id = build->id;
          Checkpoint(true);
          (void)events().Transition(store, id, JobState::kCancelled,
                                    "cancelled by the operator; the machine discarded what it "
                                    "had not built",
                                    build->actor);
          EndBuild();
        }
        break;
      case HostEvent::Kind::kUrgentDone:
        break;
      case HostEvent::Kind::kPlate:
        OnPlate(e.plate);
        break;
      case HostEvent::Kind::kReport:
        OnReport(e.report);
        break;
      case HostEvent::Kind::kReportsLost:
        if (build && build->calibration_run) {
          ++build->reports_lost;
          events().Machine(machine.name, link, "calibration: " + e.message);
        }
        break;
    }
  }

  // The plate sensor's word: clear opens the gate when nothing is on the machine.
  void OnPlate(hwlink::PlateState state) {
    plate = state;
    if (state == hwlink::PlateState::kUnknown) return;
    events().Machine(
        machine.name, link,
        fmt::format("the plate sensor reports the plate {}", hwlink::PlateStateName(state)));
    if (state != hwlink::PlateState::kClear || build ||
        !plate_sensor_opens_gate.load(std::memory_order_relaxed)) {
      return;
    }
    Result<jobstore::NextRunnable> next = store.Next(machine.name, false);
    if (!next || next->busy_with) return;  // a paused or interrupted build holds the plate
    Result<bool> clear = store.PlateClear(machine.name);
    if (!clear || *clear) return;
    const std::string actor = fmt::format("machine {} (its plate sensor)", machine.name);
    if (store.ConfirmPlateClear(machine.name, actor).ok()) {
      events().Plate(machine.name, true, actor);
      poll_due = true;
    }
  }

  void OnReport(const hwlink::MachineReport& r) {
    if (!build || !build->calibration_run || build->awaiting_handshake) return;
    if (r.kind != static_cast<uint8_t>(hwlink::ReportKind::kRoadMeasured)) return;
    Build& b = *build;
    const uint64_t index = r.road.index;
    if (index < b.plan.base || index >= b.plan.base + b.plan.size()) return;  // another program's
    if (b.measured.size() >= kMaxMeasurements) {
      ++b.measurements_dropped;
      return;
    }
    const uint64_t program_index = b.plan.ProgramIndex(index - b.plan.base);
    b.measured.push_back({r.road, ZStepOf(b.program, program_index), program_index});
  }

  // The calibration block is built: records its measurements once the last has arrived (or
  // the wait is over). True when done.
  bool FinishCalibration() {
    Build& b = *build;
    routes::CalibrationRecording& rec = *calibration;
    const uint64_t end = b.plan.base + b.plan.size();
    const auto now = Clock::now();
    if (!b.collect_until) {
      b.collect_started = now;
      b.collect_until = now + kMeasurementWait;
      rec.state = "collecting";
      activity = "collecting the machine's measurements";
    }
    // The machine keeps its reports through a link loss: the wait starts again once the link is
    // back, up to a bound.
    if (session().state() != hwlink::HostState::kConnected) {
      b.collect_until = std::min(std::max(*b.collect_until, now + kMeasurementWait),
                                 b.collect_started + kMeasurementWaitLongest);
    }
    const bool reporting = session().report_next().has_value();
    if (reporting && !session().ReportsInBelow(end) && now < *b.collect_until) return false;
    if (b.measured.empty()) {
      rec.state = "none";
      rec.message = reporting ? "the machine reported no measurements of the block's roads (it "
                                "has no road gauge?): measure the block by hand"
                              : "the machine does not report measurements (link protocol "
                                "below 1.2): measure the block by hand";
    } else {
      size_t skipped = 0;
      const std::string actor = fmt::format("machine {} (its road gauge)", machine.name);
      Result<std::vector<int64_t>> ids =
          options.measurements->Record(*b.calibration_run, b.measured, actor, skipped);
      if (!ids) {
        // Nothing the machine measured is lost: the sheet can be recorded once the cause is
        // mended.
        rec.state = "failed";
        Result<std::string> kept = options.measurements->Keep(
            *b.calibration_run, b.measured, state_dir() + "/calibration", machine.name);
        rec.message = fmt::format(
            "the machine's {} measurements could not be recorded ({}){}", b.measured.size(),
            ids.error().message(),
            kept ? fmt::format("; they are kept in {}: 'fdmctl calib measure {} --file {}' "
                               "records them",
                               *kept, *b.calibration_run, *kept)
                 : "; nor could they be kept: " + kept.error().message());
      } else {
        rec.state = ids->empty() ? "none" : "recorded";
        rec.measurements = ids->size();
        if (!ids->empty()) {
          rec.first_id = ids->front();
          rec.last_id = ids->back();
        }
        rec.skipped = skipped + b.measurements_dropped;
        rec.message = fmt::format(
            "{} measurements of the machine's road gauge recorded in calibration run {}{}{}{}",
            ids->size(), *b.calibration_run,
            skipped ? fmt::format(" ({} not of a layer of the block, left out)", skipped) : "",
            b.measurements_dropped ? fmt::format(" ({} beyond the {} kept for one block, left out)",
                                                 b.measurements_dropped, kMaxMeasurements)
                                   : "",
            session().ReportsInBelow(end) && b.reports_lost == 0
                ? ""
                : "; some reports did not arrive, so some roads have none");
      }
    }
    events().Machine(machine.name, link, "calibration: " + rec.message);
    return true;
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
    if (build->drive) {
      StopCalibration(what);
      EndBuild();  // the operator drives: the fault is theirs to clear
      return;
    }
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
    if (b.executed == 0 || b.drive) return;
    const uint64_t index = b.plan.ProgramIndex(b.executed - 1);
    const uint32_t step = ZStepOf(b.program, index);
    const auto now = Clock::now();
    if (force || step != b.recorded_step || now - b.recorded_at >= kCheckpointInterval) {
      // A report may pass whole z steps at once: each one passed is built to its end, and is
      // recorded so, so that every z step has its checkpoint.
      const uint32_t first = b.recorded_step == UINT32_MAX ? 0 : b.recorded_step + 1;
      for (uint32_t s = first; s < step; ++s) {
        if (b.plan.PositionOf(b.program.layers[s].command) >= b.plan.size()) continue;
        (void)store.RecordCheckpoint(b.id, b.program.layers[s + 1].command, s);
      }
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
        const hwlink::Command& c = b.commands[b.plan.ProgramIndex(b.submitted)];
        Result<uint64_t> index = session().Submit(c);
        if (!index) break;  // an abort in progress or a failed session: the events say what
        Track(c);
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
    if (b.executed >= b.plan.size() && b.drive) {
      if (!b.collect_until) {
        events().Machine(machine.name, link,
                         fmt::format("drive: the program's {} commands are done", b.plan.size()));
      }
      if (b.calibration_run && !FinishCalibration()) return;
      EndBuild();
      return;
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

  // A calibration block that ends before its last command records nothing.
  void StopCalibration(const std::string& why) {
    if (!build || !build->calibration_run || !calibration ||
        (calibration->state != "building" && calibration->state != "collecting")) {
      return;
    }
    calibration->state = "failed";
    calibration->message = "the block was not built to its end, so nothing was recorded: " + why;
  }

  void EndBuild() {
    StopCalibration("it was stopped");
    build.reset();
    poll_due = true;
    activity = "idle";
  }

  void Interrupt(const std::string& why) {
    if (build->drive) {
      StopCalibration("the program stopped: " + why);
      events().Machine(machine.name, link, "drive: the program stopped: " + why);
    } else if (build->cancelling) {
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
    Result<jobstore::NextRunnable> next =
        store.Next(machine.name, require_plate_clear.load(std::memory_order_relaxed));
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
    if (require_plate_clear.load(std::memory_order_relaxed) &&
        plate == hwlink::PlateState::kOccupied) {
      activity = "waiting: the sensor sees a part on the plate";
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
  // Where the head will be once what was submitted is executed (drive's jogs are relative).

  std::optional<hwlink::PointUm> head;
  uint32_t z_um = 0;

  void Track(const hwlink::Command& c) {
    if (const auto* h = std::get_if<hwlink::Home>(&c)) {
      if ((h->axes & (hwlink::kAxisX | hwlink::kAxisY)) == (hwlink::kAxisX | hwlink::kAxisY)) {
        head = hwlink::PointUm{0, 0};
      } else {
        head.reset();
      }
      if (h->axes & hwlink::kAxisZ) z_um = 0;
    } else if (const auto* t = std::get_if<hwlink::Travel>(&c)) {
      if (head) head = t->to;
    } else if (const auto* r = std::get_if<hwlink::Road>(&c)) {
      if (head && !r->points.empty()) head = r->points.back();
    } else if (const auto* z = std::get_if<hwlink::ZStep>(&c)) {
      z_um = z->z_um;
    }
  }

  // A drive that lays material leaves something on the plate: the next job waits for the plate
  // to be confirmed clear again.
  void MarkPlateBuiltOn() {
    if (store.MarkPlateOccupied(machine.name, kDriveActor).ok()) {
      events().Plate(machine.name, false, kDriveActor);
    }
  }

  Result<routes::DriveResult> SubmitDrive(const std::vector<hwlink::Command>& commands,
                                          std::string message) {
    routes::DriveResult r;
    r.first_index = session().next_index();
    for (const hwlink::Command& c : commands) {
      FDM_ASSIGN_OR_RETURN(const uint64_t index, session().Submit(c));
      (void)index;
      Track(c);
    }
    r.end_index = session().next_index();
    r.message = std::move(message);
    events().Machine(machine.name, link, "drive: " + r.message);
    return r;
  }

  Result<routes::DriveResult> Drive(const routes::DriveRequest& q) {
    using Op = routes::DriveRequest::Op;
    if (q.op == Op::kEmergencyStop) {
      FDM_RETURN_IF_ERROR(session().SendUrgent(hwlink::UrgentOp::kAbort));
      std::string what = "emergency stop sent ahead of every queued command";
      if (build && !build->drive) {
        const JobId id = build->id;
        build->cancelling = false;
        Checkpoint(true);
        (void)events().Transition(store, id, JobState::kInterrupted,
                                  "emergency stop by the operator");
        what += fmt::format("; job {} is interrupted", id);
      }
      if (build) EndBuild();
      head.reset();  // the machine stops where it is
      routes::DriveResult r;
      r.first_index = r.end_index = session().next_index();
      r.message = what;
      events().Machine(machine.name, link, "drive: " + what);
      return r;
    }
    if (build) {
      return Status::FailedPrecondition(
          build->drive ? fmt::format("machine '{}' is running a drive program", machine.name)
                       : fmt::format("machine '{}' is busy with job {}: pause or cancel it first",
                                     machine.name, build->id));
    }
    Result<jobstore::NextRunnable> next = store.Next(machine.name, false);
    if (next && next->busy_with) {
      return Status::FailedPrecondition(fmt::format(
          "machine '{}' holds job {} (paused or interrupted): resume or cancel it first",
          machine.name, *next->busy_with));
    }
    if (session().state() != hwlink::HostState::kConnected) {
      return Status::Unavailable(
          fmt::format("machine '{}' is not connected ({})", machine.name, link));
    }
    const auto um = [](double mm) { return static_cast<int64_t>(std::llround(mm * 1000.0)); };
    const auto in_range = [](double v, double lo, double hi) { return v >= lo && v <= hi; };
    const auto& env = machine.envelope_mm;
    switch (q.op) {
      case Op::kHome: {
        if (q.axes == 0 || q.axes > 7) {
          return Status::InvalidArgument("home: axes must be a combination of x, y and z");
        }
        return SubmitDrive({hwlink::Home{q.axes}}, "homing");
      }
      case Op::kJog: {
        if (!head) {
          return Status::InvalidArgument(
              "jog: the head's position is not known: home the machine first");
        }
        if (!in_range(q.speed_mm_s, 0.1, 6553.5)) {
          return Status::InvalidArgument(
              fmt::format("jog: speed {} mm/s is outside 0.1 to 6553.5 mm/s", q.speed_mm_s));
        }
        const int64_t x = head->x + um(q.dx_mm), y = head->y + um(q.dy_mm);
        const int64_t z = int64_t{z_um} + um(q.dz_mm);
        if (x < 0 || y < 0 || z < 0 || x > um(env[0]) || y > um(env[1]) || z > um(env[2])) {
          return Status::InvalidArgument(fmt::format(
              "jog: the move would leave the envelope: to ({:.3f}, {:.3f}, {:.3f}) mm, the "
              "envelope is {} x {} x {} mm",
              x / 1000.0, y / 1000.0, z / 1000.0, env[0], env[1], env[2]));
        }
        std::vector<hwlink::Command> moves;
        if (z != z_um) {
          const uint32_t delta = static_cast<uint32_t>(std::llabs(z - int64_t{z_um}));
          moves.push_back(hwlink::ZStep{static_cast<uint32_t>(z),
                                        static_cast<uint16_t>(std::min<uint32_t>(delta, 65535))});
        }
        if (x != head->x || y != head->y) {
          moves.push_back(hwlink::Travel{{static_cast<int32_t>(x), static_cast<int32_t>(y)},
                                         static_cast<uint16_t>(std::lround(q.speed_mm_s * 10))});
        }
        if (moves.empty()) return Status::InvalidArgument("jog: no move given");
        return SubmitDrive(moves, fmt::format("jog to ({:.3f}, {:.3f}, {:.3f}) mm", x / 1000.0,
                                              y / 1000.0, z / 1000.0));
      }
      case Op::kTemperature: {
        hwlink::Heater heater;
        if (q.heater == "liquefier") {
          heater = hwlink::Heater::kLiquefier;
        } else if (q.heater == "chamber") {
          heater = hwlink::Heater::kChamber;
        } else {
          return Status::InvalidArgument(
              fmt::format("temperature: heater '{}' is not liquefier or chamber", q.heater));
        }
        const double max = heater == hwlink::Heater::kLiquefier ? 350.0 : 120.0;
        if (!in_range(q.target_c, 0.0, max)) {
          return Status::InvalidArgument(fmt::format(
              "temperature: {} C is outside 0 to {} C for the {}", q.target_c, max, q.heater));
        }
        return SubmitDrive(
            {hwlink::SetTemperature{heater, static_cast<uint16_t>(std::lround(q.target_c * 10)),
                                    q.wait}},
            fmt::format("{} to {:.1f} C{}", q.heater, q.target_c, q.wait ? ", waiting" : ""));
      }
      case Op::kExtrude: {
        if (!head) {
          return Status::InvalidArgument(
              "extrude: the head's position is not known: home the machine first");
        }
        if (!in_range(q.length_mm, 0.1, 1000.0) || !in_range(q.width_mm, 0.05, 5.0) ||
            !in_range(q.thickness_mm, 0.01, 2.0)) {
          return Status::InvalidArgument(
              "extrude: length must be 0.1 to 1000 mm, width 0.05 to 5 mm, thickness 0.01 to "
              "2 mm");
        }
        const int64_t x_end = head->x + um(q.length_mm);
        if (x_end > um(env[0])) {
          return Status::InvalidArgument(
              fmt::format("extrude: a {} mm road from x = {:.3f} mm leaves the envelope ({} mm)",
                          q.length_mm, head->x / 1000.0, env[0]));
        }
        const double flow_mm3_s = q.width_mm * q.thickness_mm * options.head_speed_mm_s;
        const long flow_nl_s = std::lround(flow_mm3_s * 1000.0);
        if (flow_nl_s < 1 || flow_nl_s > 65535) {
          return Status::InvalidArgument(fmt::format(
              "extrude: the flow {:.3f} mm3/s is outside what a ROAD carries", flow_mm3_s));
        }
        hwlink::Road road;
        road.width_um = static_cast<uint16_t>(um(q.width_mm));
        road.flow_nl_s = static_cast<uint16_t>(flow_nl_s);
        road.points = {{static_cast<int32_t>(x_end), head->y}};
        Result<routes::DriveResult> r =
            SubmitDrive({road}, fmt::format("a {} mm test road, {} mm wide, {} mm thick, at "
                                            "{:.3f} mm3/s",
                                            q.length_mm, q.width_mm, q.thickness_mm, flow_mm3_s));
        if (r) MarkPlateBuiltOn();
        return r;
      }
      case Op::kProgram: {
        if (q.calibration_run) {
          if (options.measurements == nullptr) {
            return Status::FailedPrecondition("calibration_run: this fdmd records no measurements");
          }
          FDM_RETURN_IF_ERROR(
              options.measurements->CheckRun(*q.calibration_run).WithContext("calibration_run"));
        }
        FDM_ASSIGN_OR_RETURN(hwlink::ProgramFile program, hwlink::ReadProgramFile(q.program_path));
        Build b;
        b.drive = true;
        b.calibration_run = q.calibration_run;
        FDM_ASSIGN_OR_RETURN(b.commands, hwlink::DecodeCommands(program.commands));
        const size_t steps = program.layers.size();
        StreamPlan plan = StreamPlan::Whole(program);
        std::string what = fmt::format("{}: the whole program, {} commands", q.program_path,
                                       program.command_count);
        if (q.from_step || q.to_step) {
          const uint32_t from = q.from_step.value_or(1), to = q.to_step.value_or(steps);
          if (steps == 0 || from < 1 || to < from || to > steps) {
            return Status::InvalidArgument(
                fmt::format("program: z steps {} to {} are not within 1 to {}", from, to, steps));
          }
          plan = StreamPlan::FromStep(program, from - 1);
          if (to < steps) plan.pieces.back().end = program.layers[to].command;
          what = fmt::format("{}: z steps {} to {} of {}, after its homing and heating",
                             q.program_path, from, to, steps);
        }
        b.program = std::move(program);
        plan.base = session().next_index();
        b.plan = std::move(plan);
        routes::DriveResult r;
        r.first_index = b.plan.base;
        r.end_index = b.plan.base + b.plan.size();
        r.message = what;
        if (b.calibration_run) {
          calibration = routes::CalibrationRecording{};
          calibration->run = *b.calibration_run;
          calibration->end_index = r.end_index;
          calibration->message = "building the block";
          r.message += fmt::format("; the machine's measurements go to calibration run {}",
                                   *b.calibration_run);
        }
        build = std::move(b);
        activity = "running a drive program";
        MarkPlateBuiltOn();
        Advance();
        events().Machine(machine.name, link, "drive: " + what);
        return r;
      }
      case Op::kEmergencyStop:
        break;
    }
    return Status::InvalidArgument("drive: unknown operation");
  }

  // ---------------------------------------------------------------------------------------------
  // Operations (on the loop).

  Status Pause(JobId id, const std::string& actor) {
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
    b.actor = actor;
    activity = "pausing";
    Advance();
    return Status::Ok();
  }

  Status Resume(JobId id, const std::string& actor) {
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
      FDM_RETURN_IF_ERROR(events().Transition(store, id, JobState::kPrinting, "resumed", actor));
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
      Result<StreamPlan> plan = StreamPlan::Read(state_dir(), id);
      if (plan && executed > 0 && plan->size() <= b.commands.size()) {
        const uint64_t at = std::min(plan->size(), plan->PositionOf(executed - 1) + 1);
        if (session().next_index() == plan->base + at) {
          FDM_RETURN_IF_ERROR(Stream(b, *plan, at));
          FDM_RETURN_IF_ERROR(events().Transition(
              store, id, JobState::kPrinting,
              fmt::format("resumed at command {} of {}", at, b.plan.size()), actor));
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
                    step + 1, b.program.layers.size()),
        actor));
    build = std::move(b);
    activity = "printing";
    Advance();
    return Status::Ok();
  }

  Status Cancel(JobId id, const std::string& actor) {
    if (build && build->id == id && !build->awaiting_handshake) {
      Build& b = *build;
      if (b.cancelling) return Status::Ok();
      if (session().state() == hwlink::HostState::kConnected &&
          session().SendUrgent(hwlink::UrgentOp::kAbort).ok()) {
        b.cancelling = true;
        b.actor = actor;
        activity = "cancelling";
        return Status::Ok();
      }
      // No link to abort through: the machine holds nothing more than it was sent.
    }
    FDM_RETURN_IF_ERROR(
        events().Transition(store, id, JobState::kCancelled, "cancelled by the operator", actor));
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
    if (build && !build->drive) s.job = build->id;
    if (slot) {
      // The counters change with every frame; they are gathered a few times a second.
      const auto now = Clock::now();
      if (link_stats.empty() || now - link_stats_at >= kLinkStatsInterval) {
        link_stats_at = now;
        const hwlink::LinkStats st = session().stats();
        link_stats = {{"bytes_tx", double(st.bytes_tx)},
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
      s.link_stats = link_stats;
      s.exec_next = session().exec_next();
    }
    s.plate_sensor = std::string(hwlink::PlateStateName(plate));
    s.calibration = calibration;
    std::optional<routes::JobProgress> p;
    if (build && !build->awaiting_handshake && !build->drive) p = ProgressOf(*build);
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

void MachineRunner::SetRequirePlateClear(bool required) {
  impl_->require_plate_clear.store(required, std::memory_order_relaxed);
  Wake();
}

void MachineRunner::SetPlateSensorOpensGate(bool opens) {
  impl_->plate_sensor_opens_gate.store(opens, std::memory_order_relaxed);
}

void MachineRunner::Wake() {
  (void)impl_->OnLoop([this] {
    impl_->poll_due = true;
    return Status::Ok();
  });
}

Status MachineRunner::Pause(jobstore::JobId id, std::string_view actor) {
  return impl_->OnLoop([this, id, who = std::string(actor)] { return impl_->Pause(id, who); });
}
Status MachineRunner::Resume(jobstore::JobId id, std::string_view actor) {
  return impl_->OnLoop([this, id, who = std::string(actor)] { return impl_->Resume(id, who); });
}
Status MachineRunner::Cancel(jobstore::JobId id, std::string_view actor) {
  return impl_->OnLoop([this, id, who = std::string(actor)] { return impl_->Cancel(id, who); });
}

Result<routes::DriveResult> MachineRunner::Drive(const routes::DriveRequest& request) {
  Result<routes::DriveResult> result = Status::Internal("drive did not run");
  const Status s = impl_->OnLoop([&] {
    if (!impl_->slot || !impl_->transport) {
      result = Status::Unavailable(
          fmt::format("machine '{}' is not connected ({}{}{})", impl_->machine.name, impl_->link,
                      impl_->last_error.empty() ? "" : ": ", impl_->last_error));
    } else {
      result = impl_->Drive(request);
    }
    return Status::Ok();
  });
  if (!s.ok()) return s;
  return result;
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
      (void)i.Pause(i.build->id, kDaemonActor);
    }
    return Status::Ok();
  });
}

bool MachineRunner::Responsive() {
  Impl& i = *impl_;
  std::unique_lock lock(i.start_mu, std::try_to_lock);
  if (!lock.owns_lock() || !i.transport) return true;  // opening the device: no loop to stall
  // The loop marks every turn; a probe makes sure an idle one turns. Nothing here waits for it.
  i.transport->Post([&i] { i.MarkLoop(); });
  const int64_t last = i.last_loop_ns.load(std::memory_order_relaxed);
  return Clock::now().time_since_epoch().count() - last <
         std::chrono::duration_cast<Clock::duration>(kLoopSilence).count();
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
