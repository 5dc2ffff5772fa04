#include "job_follow.h"

#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <csignal>
#include <cstdio>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <utility>

#include <fmt/format.h>

#include "fdm/api/url.h"
#include "job_text.h"
#include "progress_bar.h"
#include "start_time.h"

namespace fdm::cli {
namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

constexpr auto kTick = std::chrono::milliseconds(250);
constexpr auto kFirstRetry = std::chrono::milliseconds(500);
constexpr auto kLongestRetry = std::chrono::milliseconds(5000);
// Events the stream thread holds for the follower; past this it drops the stream (and the
// follower reads the jobs again), as fdmd drops a client that falls behind.
constexpr size_t kMaxQueuedEvents = 4096;
// The unfinished jobs a poll reads to find the new ones (options.new_jobs).
constexpr int kDiscoverLimit = 20;

volatile std::sig_atomic_t g_interrupted = 0;
void OnInterrupt(int) { g_interrupted = 1; }

// SIGINT sets g_interrupted while it lives; the handler before it comes back after.
class InterruptGuard {
 public:
  InterruptGuard() {
    g_interrupted = 0;
    struct sigaction sa {};
    sa.sa_handler = OnInterrupt;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &old_);
  }
  ~InterruptGuard() { sigaction(SIGINT, &old_, nullptr); }
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;

 private:
  struct sigaction old_ {};
};

// The event stream, read on a thread of its own (ApiClient::Stream blocks) into a queue the
// follower drains. The thread is detached: a stream blocked on a quiet fdmd cannot be woken, so
// the follower sets `stop` and leaves it; it ends at the next event or with the process.
struct Feed {
  std::mutex mu;
  std::condition_variable cv;
  std::deque<api::SseEvent> events;  // guarded by mu
  std::optional<Status> ended;       // guarded by mu: why the stream stopped
  std::atomic<bool> stop{false};
};

std::shared_ptr<Feed> StartFeed(api::ApiClient client) {
  auto feed = std::make_shared<Feed>();
  std::thread([feed, client = std::move(client)]() mutable {
    const Status st = client.Stream("/v1/events", [&feed](const api::SseEvent& e) {
      if (feed->stop) return false;
      std::lock_guard lock(feed->mu);
      if (feed->events.size() >= kMaxQueuedEvents) {
        feed->ended = Status::Unavailable("fdmctl fell behind the event stream");
        feed->cv.notify_one();
        return false;
      }
      feed->events.push_back(e);
      feed->cv.notify_one();
      return true;
    });
    std::lock_guard lock(feed->mu);
    if (!feed->ended) feed->ended = st.ok() ? Status::Cancelled("stopped") : st;
    feed->cv.notify_one();
  }).detach();
  return feed;
}

size_t TerminalColumns() {
  struct winsize ws {};
  if (::ioctl(STDOUT_FILENO, TIOCGWINSZ, &ws) == 0 && ws.ws_col > 0) return ws.ws_col;
  return 80;
}

// What the follower knows of one job.
struct Followed {
  int64_t id = 0;
  json job;                // its last read (GET /v1/jobs/{id})
  json machine;            // its machine's last read while it is ready or printing, else null
  int64_t last_event = 0;  // the id of the last state change shown
  std::optional<BuildProgress> progress;
  std::string slicing;  // "roads local 100%" while slicing
  bool ended = false;
  bool dirty = true;    // to be read again
  bool joined = false;  // found while following (options.new_jobs), not named at the start
  // Plain output: the last line shown, its kind and when.
  std::string shown;
  std::string shown_kind;
  Clock::time_point shown_at{};

  std::string state() const { return StringOf(job, "state"); }
  // What a plain line shows: the state, and whether with progress. A line of the same kind as
  // the one shown waits for plain_interval.
  std::string kind() const { return state() + (progress ? "+progress" : ""); }
};

class Follower {
 public:
  Follower(DaemonClient& client, const FollowOptions& options, const std::vector<int64_t>& ids)
      : client_(client), options_(options) {
    for (int64_t id : ids) {
      Followed f;
      f.id = id;
      jobs_.push_back(std::move(f));
      newest_ = std::max(newest_, id);
    }
  }

  Result<int> Run() {
    InterruptGuard guard;
    for (Followed& f : jobs_) FDM_RETURN_IF_ERROR(Read(f));
    Render();
    if (AllEnded()) return Finish();
    std::shared_ptr<Feed> feed = StartFeed(client_.OpenStream());
    // Soon once, for what changed before the stream was open.
    Clock::time_point next_poll = Clock::now() + kFirstRetry;
    std::optional<Clock::time_point> away_since;  // the stream or fdmd is gone since
    Clock::time_point retry_at{};
    auto backoff = kFirstRetry;
    auto lose = [&](const Status& why) {
      if (feed) feed->stop = true;
      feed.reset();
      if (away_since) return;
      away_since = Clock::now();
      retry_at = *away_since + backoff;
      Notice(fmt::format("lost fdmd ({}); reconnecting", why.message()));
    };
    while (true) {
      if (g_interrupted) return Interrupted();
      if (feed) {
        std::deque<api::SseEvent> events;
        std::optional<Status> ended;
        {
          std::unique_lock lock(feed->mu);
          feed->cv.wait_for(lock, kTick,
                            [&] { return !feed->events.empty() || feed->ended.has_value(); });
          events.swap(feed->events);
          ended = feed->ended;
        }
        for (const api::SseEvent& e : events) Take(e);
        if (ended) lose(*ended);
      } else {
        std::this_thread::sleep_for(kTick);
      }
      const Clock::time_point now = Clock::now();
      if (away_since) {
        if (now < retry_at) continue;
        Status back = Discover();
        if (back.ok()) back = ReadAll(/*only_dirty=*/false);
        if (back.ok()) {
          feed = StartFeed(client_.OpenStream());
          away_since.reset();
          backoff = kFirstRetry;
          next_poll = now + options_.poll_interval;
          Notice(Reconnected());
        } else if (now - *away_since >= options_.give_up_after) {
          Notice(fmt::format(
              "fdmd has been away for {} s: {}; stopped following",
              std::chrono::duration_cast<std::chrono::seconds>(now - *away_since).count(),
              back.message()));
          return Leave(kExitUnavailable);
        } else {
          backoff = std::min(backoff * 2, kLongestRetry);
          retry_at = now + backoff;
        }
      } else {
        const bool poll = now >= next_poll;
        if (poll) next_poll = now + options_.poll_interval;
        Status read = poll ? Discover() : Status::Ok();
        if (read.ok()) read = ReadAll(/*only_dirty=*/!poll);
        if (!read.ok()) lose(read);
      }
      Render();
      if (AllEnded()) return Finish();
    }
  }

 private:
  bool AllEnded() const {
    return std::all_of(jobs_.begin(), jobs_.end(), [](const Followed& f) { return f.ended; });
  }

  Followed* Find(int64_t id) {
    for (Followed& f : jobs_) {
      if (f.id == id) return &f;
    }
    return nullptr;
  }

  // With options.new_jobs: follows job `id` too when it is newer than every job followed so far.
  void Join(int64_t id) {
    if (!options_.new_jobs || id <= newest_) return;
    Followed f;
    f.id = id;
    f.joined = true;
    jobs_.push_back(std::move(f));
    newest_ = id;
  }

  // With options.new_jobs: joins the unfinished jobs newer than those followed (the oldest first,
  // as they were submitted).
  Status Discover() {
    if (!options_.new_jobs) return Status::Ok();
    FDM_ASSIGN_OR_RETURN(const std::vector<int64_t> ids,
                         UnfinishedJobIds(client_, kDiscoverLimit, nullptr));
    for (int64_t id : ids) Join(id);
    return Status::Ok();
  }

  // Reads the jobs that have not ended (only those marked dirty, when `only_dirty`).
  Status ReadAll(bool only_dirty) {
    for (Followed& f : jobs_) {
      if (f.ended || (only_dirty && !f.dirty)) continue;
      FDM_RETURN_IF_ERROR(Read(f));
    }
    return Status::Ok();
  }

  // Reads the job (and its machine while it is ready or printing) and shows the state changes
  // not shown yet. A job that is gone was deleted.
  Status Read(Followed& f) {
    Result<json> job = client_.Get(fmt::format("/v1/jobs/{}", f.id));
    if (!job) {
      // A job named at the start must be there; a joined one may be deleted before it is read.
      if (job.error().code() != StatusCode::kNotFound || (f.job.is_null() && !f.joined)) {
        return job.error();
      }
      Flush(f);
      f.job["state"] = "deleted";
      End(f, fmt::format("job {} was deleted", f.id));
      return Status::Ok();
    }
    f.dirty = false;
    const json* events = MemberOf(*job, "events");
    if (events && events->is_array() && !events->empty() &&
        IntOf(events->back(), "id") > f.last_event) {
      Flush(f);
      for (const json& e : *events) {
        const int64_t id = IntOf(e, "id");
        if (id <= f.last_event) continue;
        f.last_event = id;
        if (!options_.json) Line(EventLine(f.id, e, NowUnixMs()));
      }
    }
    f.job = std::move(*job);
    const std::string state = f.state();
    if (const json* p = MemberOf(f.job, "progress")) {
      f.progress = ProgressFromJson(*p);
    } else if (state != "paused") {
      f.progress.reset();
    }
    if (state != "slicing") f.slicing.clear();
    f.machine = nullptr;
    if (state == "ready" || state == "printing") {
      const std::string target = "/v1/machines/" + api::PercentEncode(StringOf(f.job, "machine"));
      Result<json> machine = client_.Get(target);
      if (machine) {
        f.machine = std::move(*machine);
      } else if (machine.error().code() == StatusCode::kUnavailable) {
        return machine.error();
      }
    }
    if (IsEndState(state)) End(f, EndLine(f.job));
    return Status::Ok();
  }

  void End(Followed& f, const std::string& line) {
    f.ended = true;
    if (options_.json) {
      PrintJson({{"event", "end"}, {"data", f.job}}, /*one_line=*/true);
      return;
    }
    Line(line);
  }

  // An event from the stream.
  void Take(const api::SseEvent& e) {
    const json data = json::parse(e.data, nullptr, /*allow_exceptions=*/false);
    if (!data.is_object()) return;
    bool ours = false;
    if (e.type == "machine") {
      const std::string name = StringOf(data, "machine");
      for (Followed& f : jobs_) {
        if (!f.ended && StringOf(f.job, "machine") == name) ours = f.dirty = true;
      }
    } else {
      if (e.type == "job" && !IsEndState(StringOf(data, "state"))) Join(IntOf(data, "job"));
      Followed* f = Find(IntOf(data, "job"));
      if (f == nullptr || f->ended) return;
      ours = true;
      if (e.type == "job") {
        f->dirty = true;
      } else if (e.type == "progress") {
        f->progress = ProgressFromJson(data);
      } else if (e.type == "slicing") {
        f->slicing = fmt::format("{} {:.0f}%", StringOf(data, "stage"),
                                 std::clamp(NumberOf(data, "fraction"), 0.0, 1.0) * 100);
      }
    }
    if (ours && options_.json) {
      PrintJson({{"event", e.type}, {"id", e.id}, {"data", data}}, /*one_line=*/true);
    }
  }

  // The job's line: its progress while it prints, else what it waits for or is doing.
  std::string JobLine(const Followed& f, bool terminal) const {
    const std::string state = f.state();
    const int64_t now = NowUnixMs();
    const json* machine = f.machine.is_null() ? nullptr : &f.machine;
    if (state == "printing" && f.progress) {
      if (!terminal) {
        return fmt::format("job {} {}: {}", f.id, JobSituation(f.job, machine, now),
                           ProgressWords(*f.progress, now));
      }
      // "pausing", "cancelling" until the machine has stopped.
      const std::string activity = machine ? StringOf(*machine, "activity") : "";
      const std::string head = fmt::format(
          "job {} {}", f.id, activity.empty() || activity == "printing" ? "" : activity + " ");
      const size_t columns = TerminalColumns();
      return head +
             ProgressLine(*f.progress, now, columns > head.size() ? columns - head.size() : 1);
    }
    if (state == "slicing" && !f.slicing.empty()) {
      return fmt::format("job {} slicing: {}", f.id, f.slicing);
    }
    return fmt::format("job {} {}", f.id, JobSituation(f.job, machine, now));
  }

  // Plain output: shows the job's line now if it changed since it was last shown (progress held
  // back by plain_interval), so its latest progress comes before the next state change.
  void Flush(Followed& f) {
    if (options_.json || options_.terminal || f.job.is_null()) return;
    std::string line = JobLine(f, false);
    if (line == f.shown) return;
    Line(line);
    f.shown = std::move(line);
    f.shown_kind = f.kind();
    f.shown_at = Clock::now();
  }

  void Render() {
    if (options_.json) return;
    if (options_.terminal) {
      std::vector<std::string> lines;
      for (const Followed& f : jobs_) {
        if (!f.ended) lines.push_back(JobLine(f, true));
      }
      if (lines != block_ || drawn_ != lines.size()) Draw(std::move(lines));
      return;
    }
    // A changed line of the same state (progress) waits for plain_interval; Flush shows it
    // sooner when the state changes.
    const Clock::time_point now = Clock::now();
    for (Followed& f : jobs_) {
      if (f.ended || (f.kind() == f.shown_kind && now - f.shown_at < options_.plain_interval)) {
        continue;
      }
      Flush(f);
    }
  }

  // Terminal: clears the lines drawn and draws `lines`, the cursor left at the end of the last.
  void Draw(std::vector<std::string> lines) {
    std::string out = Erase();
    const size_t columns = TerminalColumns();
    for (size_t i = 0; i < lines.size(); ++i) {
      out += FitToWidth(lines[i], columns);
      if (i + 1 < lines.size()) out += '\n';
    }
    drawn_ = lines.size();
    block_ = std::move(lines);
    Write(out);
  }

  std::string Erase() {
    if (drawn_ == 0) return "";
    std::string out = "\r\033[K";
    for (size_t i = 1; i < drawn_; ++i) out += "\033[A\033[K";
    drawn_ = 0;
    return out;
  }

  static void Write(const std::string& text) {
    std::fwrite(text.data(), 1, text.size(), stdout);
    std::fflush(stdout);
  }

  // A line of the log: above the redrawn lines on a terminal (they are drawn again at the next
  // Render).
  void Line(const std::string& text) {
    if (options_.terminal) {
      Write(Erase() + text + "\n");
      block_.clear();
    } else {
      Write(text + "\n");
    }
  }

  // A message about following itself: a line of the log, or stderr beside JSON output.
  void Notice(const std::string& text) {
    if (options_.json) {
      fmt::print(stderr, "fdmctl: {}\n", text);
    } else {
      Line(text);
    }
  }

  std::string Reconnected() const {
    std::string out = "reconnected to fdmd:";
    for (const Followed& f : jobs_) out += fmt::format(" job {} is {};", f.id, f.state());
    out.pop_back();
    return out;
  }

  // Leaves the terminal's lines as they are, below them the cursor.
  int Leave(int code) {
    if (options_.terminal && drawn_ > 0) Write("\n");
    drawn_ = 0;
    return code;
  }

  int Interrupted() {
    Leave(0);
    for (const Followed& f : jobs_) {
      if (f.ended) continue;
      fmt::print(stderr,
                 "fdmctl: stopped following; job {} goes on (fdmctl status {} --follow follows "
                 "it again, fdmctl cancel {} stops it)\n",
                 f.id, f.id, f.id);
    }
    return kExitCancelled;
  }

  int Finish() {
    Leave(0);
    for (const Followed& f : jobs_) {
      if (f.state() != "done") return kExitFailure;
    }
    return kExitOk;
  }

  DaemonClient& client_;
  FollowOptions options_;
  std::vector<Followed> jobs_;
  int64_t newest_ = 0;              // the newest job followed (options.new_jobs joins newer)
  std::vector<std::string> block_;  // the lines drawn on the terminal
  size_t drawn_ = 0;
};

}  // namespace

FollowOptions FollowOptionsForStdout(bool json) {
  FollowOptions o;
  o.json = json;
  const std::optional<std::string> term = SystemEnv("TERM");
  o.terminal = !json && ::isatty(STDOUT_FILENO) == 1 && term.value_or("dumb") != "dumb";
  return o;
}

Result<std::vector<int64_t>> UnfinishedJobIds(DaemonClient& client, int limit, bool* more) {
  FDM_ASSIGN_OR_RETURN(const json page, client.Get(fmt::format("/v1/jobs?state={}&limit={}",
                                                               kUnfinishedStates, limit)));
  std::vector<int64_t> ids;
  if (const json* jobs = MemberOf(page, "jobs"); jobs && jobs->is_array()) {
    for (const json& job : *jobs) ids.push_back(IntOf(job, "id"));
  }
  std::sort(ids.begin(), ids.end());
  if (more != nullptr) *more = MemberOf(page, "next_before") != nullptr;
  return ids;
}

Result<int> FollowJobs(DaemonClient& client, const std::vector<int64_t>& jobs,
                       const FollowOptions& options) {
  if (jobs.empty()) return Status::InvalidArgument("no job to follow");
  Follower follower(client, options, jobs);
  return follower.Run();
}

}  // namespace fdm::cli
