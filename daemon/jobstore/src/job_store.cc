#include "fdm/jobstore/job_store.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>

#include <fmt/format.h>

#include "fdm/common/input_file.h"
#include "fdm/common/utf8.h"
#include "fdm/sqlite/sqlite.h"
#include "schema.h"

namespace fdm::jobstore {

using sql::Statement;
using sql::Transaction;

namespace {

constexpr std::string_view kJobColumns =
    "id, name, state, method, profile, machine, priority, not_before_unix_ms, created_unix_ms, "
    "updated_unix_ms, (SELECT count(*) FROM job_parts p WHERE p.job_id = jobs.id), "
    "checkpoint_command_index, checkpoint_z_step, checkpoint_unix_ms";

int64_t SystemClockMs() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// A label (a job, part, profile or machine name, an actor, a reason): UTF-8 without control
// characters, at most `max_bytes`, and not empty unless `may_be_empty`.
Status CheckLabel(std::string_view what, std::string_view text, size_t max_bytes,
                  bool may_be_empty = false) {
  if (text.empty() && !may_be_empty)
    return Status::InvalidArgument(fmt::format("{} is empty", what));
  if (text.size() > max_bytes) {
    return Status::InvalidArgument(
        fmt::format("{} has {} bytes; at most {}", what, text.size(), max_bytes));
  }
  if (!IsValidUtf8(text)) return Status::InvalidArgument(fmt::format("{} is not UTF-8", what));
  for (unsigned char c : text) {
    if (c < 0x20 || c == 0x7f) {
      return Status::InvalidArgument(
          fmt::format("{} holds the control character {:#04x}", what, static_cast<int>(c)));
    }
  }
  return Status::Ok();
}

JobState StateOf(const std::string& name) {
  // The schema's CHECK admits only the names of JobState.
  return ParseJobState(name).value_or(JobState::kQueued);
}

JobRecord ReadJob(const Statement& s) {
  JobRecord j;
  j.id = s.Int(0);
  j.name = s.Text(1);
  j.state = StateOf(s.Text(2));
  j.method = s.Text(3);
  j.profile = s.Text(4);
  j.machine = s.Text(5);
  j.priority = static_cast<int>(s.Int(6));
  j.not_before_unix_ms = s.OptionalInt(7);
  j.created_unix_ms = s.Int(8);
  j.updated_unix_ms = s.Int(9);
  j.part_count = static_cast<size_t>(s.Int(10));
  if (!s.IsNull(11)) {
    j.checkpoint =
        Checkpoint{static_cast<uint64_t>(s.Int(11)), static_cast<uint32_t>(s.Int(12)), s.Int(13)};
  }
  return j;
}

std::string StateList(const std::vector<JobState>& states) {
  std::string out = ",";
  for (JobState s : states) out += fmt::format("{},", JobStateName(s));
  return out;
}

}  // namespace

struct JobStore::Impl {
  std::string path;
  sql::Connection db;
  PartStore parts;
  JobStoreOptions options;
  // Prepared once: the statements of the hot paths.
  Statement checkpoint_job;
  Statement checkpoint_step;
  Statement list;
  Statement show_job;

  Impl(std::string p, sql::Connection c, PartStore ps, JobStoreOptions o)
      : path(std::move(p)), db(std::move(c)), parts(std::move(ps)), options(std::move(o)) {}

  int64_t Now() const { return options.clock ? options.clock() : SystemClockMs(); }

  Result<JobState> CurrentState(JobId id) {
    FDM_ASSIGN_OR_RETURN(Statement s, db.Prepare("SELECT state FROM jobs WHERE id = ?"));
    s.Bind(1, id);
    FDM_ASSIGN_OR_RETURN(bool row, s.Step());
    if (!row) return Status::NotFound(fmt::format("no job {}", id));
    return StateOf(s.Text(0));
  }

  Status InsertEvent(JobId id, int64_t now, std::optional<JobState> from, JobState to,
                     std::string_view reason, std::string_view actor) {
    FDM_ASSIGN_OR_RETURN(Statement s, db.Prepare("INSERT INTO job_events (job_id, at_unix_ms, "
                                                 "from_state, to_state, reason, actor) VALUES "
                                                 "(?, ?, ?, ?, ?, ?)"));
    s.Bind(1, id).Bind(2, now).Bind(4, JobStateName(to)).Bind(5, reason).Bind(6, actor);
    if (from) {
      s.Bind(3, JobStateName(*from));
    } else {
      s.BindNull(3);
    }
    return s.Run();
  }

  Status SetPlate(std::string_view machine, bool clear, int64_t now, std::string_view actor) {
    FDM_ASSIGN_OR_RETURN(
        Statement s,
        db.Prepare(
            "INSERT INTO plates (machine, clear, changed_unix_ms, actor) VALUES (?, ?, ?, ?) "
            "ON CONFLICT (machine) DO UPDATE SET clear = excluded.clear, "
            "changed_unix_ms = excluded.changed_unix_ms, actor = excluded.actor"));
    s.Bind(1, machine).Bind(2, clear ? 1 : 0).Bind(3, now).Bind(4, actor);
    return s.Run();
  }

  // The transition inside an open transaction.
  Status Move(JobId id, JobState to, std::string_view reason, std::string_view actor) {
    FDM_ASSIGN_OR_RETURN(const JobState from, CurrentState(id));
    if (!IsLegalTransition(from, to)) {
      std::vector<std::string_view> allowed;
      for (const JobTransition& t : LegalTransitions()) {
        if (t.from == from) allowed.push_back(JobStateName(t.to));
      }
      return Status::FailedPrecondition(fmt::format(
          "job {} is {}: it cannot become {} ({})", id, JobStateName(from), JobStateName(to),
          allowed.empty() ? fmt::format("{} is final", JobStateName(from))
                          : fmt::format("from {} it can become {}", JobStateName(from),
                                        fmt::join(allowed, ", "))));
    }
    std::string_view why = reason;
    if (why.empty()) {
      for (const JobTransition& t : LegalTransitions()) {
        if (t.from == from && t.to == to) why = t.meaning;
      }
    }
    const int64_t now = Now();
    FDM_ASSIGN_OR_RETURN(Statement u,
                         db.Prepare("UPDATE jobs SET state = ?, updated_unix_ms = ? WHERE id = ?"));
    u.Bind(1, JobStateName(to)).Bind(2, now).Bind(3, id);
    FDM_RETURN_IF_ERROR(u.Run());
    FDM_RETURN_IF_ERROR(InsertEvent(id, now, from, to, why, actor));
    if (to == JobState::kPrinting) {
      FDM_ASSIGN_OR_RETURN(Statement m, db.Prepare("SELECT machine FROM jobs WHERE id = ?"));
      m.Bind(1, id);
      FDM_RETURN_IF_ERROR(m.Step());
      FDM_RETURN_IF_ERROR(SetPlate(m.Text(0), false, now, actor));
    }
    return Status::Ok();
  }
};

JobStore::JobStore(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
JobStore::JobStore(JobStore&&) noexcept = default;
JobStore& JobStore::operator=(JobStore&&) noexcept = default;
JobStore::~JobStore() = default;

const std::string& JobStore::database_path() const { return impl_->path; }
const PartStore& JobStore::parts() const { return impl_->parts; }

Result<JobStore> JobStore::Open(const std::string& state_directory,
                                const JobStoreOptions& options) {
  std::error_code ec;
  std::filesystem::create_directories(state_directory, ec);
  if (ec || !std::filesystem::is_directory(state_directory, ec)) {
    return Status::IoError(fmt::format("{}: cannot create the state directory: {}", state_directory,
                                       ec ? ec.message() : "not a folder"));
  }
  FDM_ASSIGN_OR_RETURN(PartStore parts,
                       PartStore::Open(state_directory + "/parts", options.max_parts_bytes));
  const std::string path = state_directory + "/jobs.sqlite";
  FDM_ASSIGN_OR_RETURN(sql::Connection db,
                       sql::Connection::Open(path, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE));
  sqlite3_busy_timeout(db.get(), options.busy_timeout_ms);
  // Read before anything is written, so another program's file is left as it was.
  FDM_RETURN_IF_ERROR(ReadJobStoreVersion(db, path));
  FDM_ASSIGN_OR_RETURN(const std::string mode, db.QueryText("PRAGMA journal_mode = WAL"));
  if (mode != "wal") {
    return Status::IoError(fmt::format("{}: cannot switch to WAL mode (got '{}')", path, mode));
  }
  FDM_RETURN_IF_ERROR(db.Exec(options.durability == Durability::kPowerLoss
                                  ? "PRAGMA synchronous = FULL; PRAGMA foreign_keys = ON"
                                  : "PRAGMA synchronous = NORMAL; PRAGMA foreign_keys = ON"));
  {
    FDM_ASSIGN_OR_RETURN(Transaction tx, Transaction::Begin(db, Transaction::Kind::kImmediate));
    // Another process may have migrated meanwhile.
    FDM_ASSIGN_OR_RETURN(const int version, ReadJobStoreVersion(db, path));
    if (version < kJobStoreSchemaVersion) FDM_RETURN_IF_ERROR(MigrateJobStore(db, version));
    FDM_RETURN_IF_ERROR(tx.Commit());
  }

  auto impl = std::make_unique<Impl>(path, std::move(db), std::move(parts), options);
  FDM_ASSIGN_OR_RETURN(
      impl->checkpoint_job,
      impl->db.Prepare("UPDATE jobs SET checkpoint_command_index = ?, "
                       "checkpoint_z_step = ?, checkpoint_unix_ms = ? WHERE id = ? "
                       "AND state IN ('printing', 'paused', 'interrupted')"));
  FDM_ASSIGN_OR_RETURN(
      impl->checkpoint_step,
      impl->db.Prepare("INSERT INTO checkpoints (job_id, z_step, command_index, at_unix_ms) "
                       "VALUES (?, ?, ?, ?) ON CONFLICT (job_id, z_step) DO UPDATE SET "
                       "command_index = excluded.command_index, at_unix_ms = excluded.at_unix_ms"));
  FDM_ASSIGN_OR_RETURN(
      impl->list,
      impl->db.Prepare(fmt::format(
          "SELECT {} FROM jobs WHERE (?1 = ',' OR instr(?1, ',' || state || ',') > 0) AND "
          "(?2 IS NULL OR machine = ?2) AND (?3 IS NULL OR id < ?3) ORDER BY id DESC LIMIT ?4",
          kJobColumns)));
  FDM_ASSIGN_OR_RETURN(impl->show_job, impl->db.Prepare(fmt::format(
                                           "SELECT {} FROM jobs WHERE id = ?", kJobColumns)));
  return JobStore(std::move(impl));
}

Result<StoredPart> JobStore::StorePart(std::string_view bytes) {
  // The file first: a row never names a part that is not on disk whole.
  FDM_ASSIGN_OR_RETURN(StoredPart part, impl_->parts.Put(bytes));
  FDM_ASSIGN_OR_RETURN(Statement s, impl_->db.Prepare("INSERT INTO parts (hash, size_bytes, "
                                                      "stored_unix_ms) VALUES (?, ?, ?) ON "
                                                      "CONFLICT (hash) DO NOTHING"));
  s.Bind(1, part.hash).Bind(2, static_cast<int64_t>(part.bytes)).Bind(3, impl_->Now());
  FDM_RETURN_IF_ERROR(s.Run());
  return part;
}

Result<std::optional<StoredPart>> JobStore::FindPart(std::string_view hash) {
  FDM_ASSIGN_OR_RETURN(Statement s,
                       impl_->db.Prepare("SELECT size_bytes FROM parts WHERE hash = ?"));
  s.Bind(1, hash);
  FDM_ASSIGN_OR_RETURN(bool row, s.Step());
  if (!row) return std::optional<StoredPart>();
  return std::optional<StoredPart>(StoredPart{std::string(hash), static_cast<uint64_t>(s.Int(0))});
}

Result<JobId> JobStore::Submit(const NewJob& job, std::string_view actor) {
  FDM_RETURN_IF_ERROR(CheckLabel("the job's name", job.name, kMaxNameBytes));
  FDM_RETURN_IF_ERROR(CheckLabel("the actor", actor, kMaxNameBytes));
  FDM_RETURN_IF_ERROR(CheckLabel("the profile", job.profile, 64));
  FDM_RETURN_IF_ERROR(CheckLabel("the machine", job.machine, 64));
  if (job.method != "local" && job.method != "conventional" && job.method != "uniform") {
    return Status::InvalidArgument(
        fmt::format("slicing method '{}' is not one of local, conventional, uniform", job.method));
  }
  if (job.priority < kMinPriority || job.priority > kMaxPriority) {
    return Status::InvalidArgument(
        fmt::format("priority {} is outside {} to {}", job.priority, kMinPriority, kMaxPriority));
  }
  if (job.parts.empty()) return Status::InvalidArgument("a job needs at least one part");
  if (job.parts.size() > kMaxPartsPerJob) {
    return Status::InvalidArgument(
        fmt::format("a job has at most {} parts, not {}", kMaxPartsPerJob, job.parts.size()));
  }

  FDM_ASSIGN_OR_RETURN(Transaction tx,
                       Transaction::Begin(impl_->db, Transaction::Kind::kImmediate));
  FDM_ASSIGN_OR_RETURN(Statement size, impl_->db.Prepare("SELECT size_bytes FROM parts WHERE "
                                                         "hash = ?"));
  uint64_t total = 0;
  std::vector<uint64_t> sizes;
  for (size_t i = 0; i < job.parts.size(); ++i) {
    const JobPart& p = job.parts[i];
    const std::string what = fmt::format("part {}", i + 1);
    FDM_RETURN_IF_ERROR(CheckLabel(what + "'s name", p.name, kMaxNameBytes));
    if (!PartStore::IsHash(p.hash)) {
      return Status::InvalidArgument(
          fmt::format("{} ({}): '{}' is not a part hash (16 hex digits)", what, p.name, p.hash));
    }
    if (p.corner_mm) {
      for (double x : *p.corner_mm) {
        if (!std::isfinite(x) || std::abs(x) > 10000.0) {
          return Status::InvalidArgument(fmt::format(
              "{} ({}): corner coordinate {} mm is outside -10000 to 10000 mm", what, p.name, x));
        }
      }
    }
    size.Reset();
    size.Bind(1, p.hash);
    FDM_ASSIGN_OR_RETURN(bool found, size.Step());
    if (!found) {
      return Status::NotFound(fmt::format("{} ({}): no stored part {}", what, p.name, p.hash));
    }
    sizes.push_back(static_cast<uint64_t>(size.Int(0)));
    total += sizes.back();
  }
  if (total > impl_->options.max_parts_bytes) {
    return Status::OutOfRange(fmt::format("the job's parts hold {}, over the limit of {}",
                                          DescribeByteCount(total),
                                          DescribeByteCount(impl_->options.max_parts_bytes)));
  }

  const int64_t now = impl_->Now();
  FDM_ASSIGN_OR_RETURN(
      Statement insert,
      impl_->db.Prepare("INSERT INTO jobs (name, state, method, profile, machine, priority, "
                        "not_before_unix_ms, created_unix_ms, updated_unix_ms) VALUES "
                        "(?, 'queued', ?, ?, ?, ?, ?, ?, ?)"));
  insert.Bind(1, job.name).Bind(2, job.method).Bind(3, job.profile).Bind(4, job.machine);
  insert.Bind(5, job.priority).Bind(6, job.not_before_unix_ms).Bind(7, now).Bind(8, now);
  FDM_RETURN_IF_ERROR(insert.Run());
  const JobId id = impl_->db.LastInsertRowId();
  FDM_ASSIGN_OR_RETURN(
      Statement part,
      impl_->db.Prepare("INSERT INTO job_parts (job_id, idx, name, part_hash, corner_x_mm, "
                        "corner_y_mm, corner_z_mm) VALUES (?, ?, ?, ?, ?, ?, ?)"));
  for (size_t i = 0; i < job.parts.size(); ++i) {
    const JobPart& p = job.parts[i];
    part.Reset();
    part.Bind(1, id).Bind(2, static_cast<int64_t>(i)).Bind(3, p.name).Bind(4, p.hash);
    for (int k = 0; k < 3; ++k) {
      part.Bind(5 + k, p.corner_mm ? std::optional<double>((*p.corner_mm)[k]) : std::nullopt);
    }
    FDM_RETURN_IF_ERROR(part.Run());
  }
  FDM_RETURN_IF_ERROR(
      impl_->InsertEvent(id, now, std::nullopt, JobState::kQueued, "submitted", actor));
  FDM_RETURN_IF_ERROR(tx.Commit());
  return id;
}

Status JobStore::Transition(JobId id, JobState to, std::string_view reason,
                            std::string_view actor) {
  FDM_RETURN_IF_ERROR(CheckLabel("the actor", actor, kMaxNameBytes));
  FDM_RETURN_IF_ERROR(CheckLabel("the reason", reason, kMaxReasonBytes, /*may_be_empty=*/true));
  FDM_ASSIGN_OR_RETURN(Transaction tx,
                       Transaction::Begin(impl_->db, Transaction::Kind::kImmediate));
  FDM_RETURN_IF_ERROR(impl_->Move(id, to, reason, actor));
  return tx.Commit();
}

Status JobStore::RecordCheckpoint(JobId id, uint64_t command_index, uint32_t z_step) {
  if (command_index > static_cast<uint64_t>(INT64_MAX)) {
    return Status::InvalidArgument(fmt::format("command index {} is too large", command_index));
  }
  FDM_ASSIGN_OR_RETURN(Transaction tx,
                       Transaction::Begin(impl_->db, Transaction::Kind::kImmediate));
  const int64_t now = impl_->Now();
  Statement& job = impl_->checkpoint_job;
  job.Bind(1, static_cast<int64_t>(command_index)).Bind(2, static_cast<int64_t>(z_step));
  job.Bind(3, now).Bind(4, id);
  FDM_RETURN_IF_ERROR(job.Run());
  if (sqlite3_changes(impl_->db.get()) == 0) {
    FDM_ASSIGN_OR_RETURN(const JobState state, impl_->CurrentState(id));
    return Status::FailedPrecondition(
        fmt::format("job {} is {}: only a printing, paused or interrupted job records checkpoints",
                    id, JobStateName(state)));
  }
  Statement& step = impl_->checkpoint_step;
  step.Bind(1, id).Bind(2, static_cast<int64_t>(z_step));
  step.Bind(3, static_cast<int64_t>(command_index)).Bind(4, now);
  FDM_RETURN_IF_ERROR(step.Run());
  return tx.Commit();
}

Result<ListPage> JobStore::List(const ListQuery& query) {
  if (query.limit == 0 || query.limit > kMaxListLimit) {
    return Status::InvalidArgument(
        fmt::format("a page holds 1 to {} jobs, not {}", kMaxListLimit, query.limit));
  }
  Statement& s = impl_->list;
  s.Reset();
  s.Bind(1, StateList(query.states));
  if (query.machine) {
    s.Bind(2, *query.machine);
  } else {
    s.BindNull(2);
  }
  s.Bind(3, query.before ? std::optional<int64_t>(*query.before) : std::nullopt);
  s.Bind(4, static_cast<int64_t>(query.limit));
  ListPage page;
  while (true) {
    FDM_ASSIGN_OR_RETURN(bool row, s.Step());
    if (!row) break;
    page.jobs.push_back(ReadJob(s));
  }
  s.Reset();
  if (page.jobs.size() == query.limit) page.next_before = page.jobs.back().id;
  return page;
}

Result<JobDetail> JobStore::Show(JobId id) {
  // One read transaction: the job, its parts and its events as of one moment.
  FDM_ASSIGN_OR_RETURN(Transaction tx, Transaction::Begin(impl_->db, Transaction::Kind::kDeferred));
  JobDetail d;
  Statement& s = impl_->show_job;
  s.Reset();
  s.Bind(1, id);
  FDM_ASSIGN_OR_RETURN(bool found, s.Step());
  if (!found) return Status::NotFound(fmt::format("no job {}", id));
  d.job = ReadJob(s);
  s.Reset();

  FDM_ASSIGN_OR_RETURN(Statement parts,
                       impl_->db.Prepare("SELECT p.name, p.part_hash, s.size_bytes, p.corner_x_mm, "
                                         "p.corner_y_mm, p.corner_z_mm FROM job_parts p JOIN parts "
                                         "s ON s.hash = p.part_hash WHERE p.job_id = ? ORDER BY "
                                         "p.idx"));
  parts.Bind(1, id);
  while (true) {
    FDM_ASSIGN_OR_RETURN(bool row, parts.Step());
    if (!row) break;
    JobPart p{parts.Text(0), parts.Text(1), static_cast<uint64_t>(parts.Int(2)), std::nullopt};
    if (!parts.IsNull(3)) p.corner_mm = {parts.Double(3), parts.Double(4), parts.Double(5)};
    d.parts.push_back(std::move(p));
  }
  FDM_ASSIGN_OR_RETURN(Statement events,
                       impl_->db.Prepare("SELECT id, at_unix_ms, from_state, to_state, reason, "
                                         "actor FROM job_events WHERE job_id = ? ORDER BY id"));
  events.Bind(1, id);
  while (true) {
    FDM_ASSIGN_OR_RETURN(bool row, events.Step());
    if (!row) break;
    JobEvent e;
    e.id = events.Int(0);
    e.at_unix_ms = events.Int(1);
    if (!events.IsNull(2)) e.from = StateOf(events.Text(2));
    e.to = StateOf(events.Text(3));
    e.reason = events.Text(4);
    e.actor = events.Text(5);
    d.events.push_back(std::move(e));
  }
  FDM_ASSIGN_OR_RETURN(Statement steps,
                       impl_->db.Prepare("SELECT command_index, z_step, at_unix_ms FROM "
                                         "checkpoints WHERE job_id = ? ORDER BY z_step"));
  steps.Bind(1, id);
  while (true) {
    FDM_ASSIGN_OR_RETURN(bool row, steps.Step());
    if (!row) break;
    d.steps.push_back(
        {static_cast<uint64_t>(steps.Int(0)), static_cast<uint32_t>(steps.Int(1)), steps.Int(2)});
  }
  FDM_RETURN_IF_ERROR(tx.Commit());
  return d;
}

Result<std::vector<std::pair<JobState, int64_t>>> JobStore::CountByState() {
  FDM_ASSIGN_OR_RETURN(Statement s,
                       impl_->db.Prepare("SELECT state, count(*) FROM jobs GROUP BY state"));
  std::vector<std::pair<JobState, int64_t>> counts;
  for (JobState state : kAllJobStates) counts.emplace_back(state, 0);
  while (true) {
    FDM_ASSIGN_OR_RETURN(bool row, s.Step());
    if (!row) break;
    const JobState state = StateOf(s.Text(0));
    for (auto& [st, n] : counts) {
      if (st == state) n = s.Int(1);
    }
  }
  return counts;
}

Status JobStore::Delete(JobId id) {
  FDM_ASSIGN_OR_RETURN(Transaction tx,
                       Transaction::Begin(impl_->db, Transaction::Kind::kImmediate));
  FDM_ASSIGN_OR_RETURN(const JobState state, impl_->CurrentState(id));
  if (state != JobState::kDone && state != JobState::kFailed && state != JobState::kCancelled) {
    return Status::FailedPrecondition(
        fmt::format("job {} is {}: only a done, failed or cancelled job can be deleted (cancel "
                    "it first)",
                    id, JobStateName(state)));
  }
  // The part list, the events and the checkpoints go with the row (ON DELETE CASCADE).
  FDM_ASSIGN_OR_RETURN(Statement s, impl_->db.Prepare("DELETE FROM jobs WHERE id = ?"));
  s.Bind(1, id);
  FDM_RETURN_IF_ERROR(s.Run());
  return tx.Commit();
}

Result<NextRunnable> JobStore::Next(std::string_view machine, bool require_plate_clear) {
  FDM_ASSIGN_OR_RETURN(Transaction tx, Transaction::Begin(impl_->db, Transaction::Kind::kDeferred));
  NextRunnable next;
  const int64_t now = impl_->Now();
  FDM_ASSIGN_OR_RETURN(Statement busy,
                       impl_->db.Prepare("SELECT id FROM jobs WHERE machine = ? AND state IN "
                                         "('printing', 'paused', 'interrupted') ORDER BY id "
                                         "LIMIT 1"));
  busy.Bind(1, machine);
  FDM_ASSIGN_OR_RETURN(bool is_busy, busy.Step());
  if (is_busy) next.busy_with = busy.Int(0);

  FDM_ASSIGN_OR_RETURN(Statement wake,
                       impl_->db.Prepare("SELECT min(not_before_unix_ms) FROM jobs WHERE machine "
                                         "= ? AND state = 'ready' AND not_before_unix_ms > ?"));
  wake.Bind(1, machine).Bind(2, now);
  FDM_RETURN_IF_ERROR(wake.Step());
  next.wake_at_unix_ms = wake.OptionalInt(0);

  FDM_ASSIGN_OR_RETURN(
      Statement ready,
      impl_->db.Prepare(fmt::format("SELECT {} FROM jobs WHERE machine = ? AND state = 'ready' AND "
                                    "(not_before_unix_ms IS NULL OR not_before_unix_ms <= ?) "
                                    "ORDER BY priority DESC, id LIMIT 1",
                                    kJobColumns)));
  ready.Bind(1, machine).Bind(2, now);
  FDM_ASSIGN_OR_RETURN(bool has_ready, ready.Step());
  if (has_ready && !next.busy_with) {
    bool clear = true;
    if (require_plate_clear) {
      FDM_ASSIGN_OR_RETURN(clear, PlateClear(machine));
    }
    if (clear) {
      next.job = ReadJob(ready);
    } else {
      next.waiting_for_plate = true;
    }
  }
  FDM_RETURN_IF_ERROR(tx.Commit());
  return next;
}

Status JobStore::ConfirmPlateClear(std::string_view machine, std::string_view actor) {
  FDM_RETURN_IF_ERROR(CheckLabel("the machine", machine, 64));
  FDM_RETURN_IF_ERROR(CheckLabel("the actor", actor, kMaxNameBytes));
  return impl_->SetPlate(machine, true, impl_->Now(), actor);
}

Status JobStore::MarkPlateOccupied(std::string_view machine, std::string_view actor) {
  FDM_RETURN_IF_ERROR(CheckLabel("the machine", machine, 64));
  FDM_RETURN_IF_ERROR(CheckLabel("the actor", actor, kMaxNameBytes));
  return impl_->SetPlate(machine, false, impl_->Now(), actor);
}

Result<bool> JobStore::PlateClear(std::string_view machine) {
  FDM_ASSIGN_OR_RETURN(Statement s,
                       impl_->db.Prepare("SELECT clear FROM plates WHERE machine = ?"));
  s.Bind(1, machine);
  FDM_ASSIGN_OR_RETURN(bool row, s.Step());
  return row && s.Int(0) == 1;
}

Result<std::vector<RecoveredJob>> JobStore::RecoverAfterRestart(std::string_view actor) {
  FDM_RETURN_IF_ERROR(CheckLabel("the actor", actor, kMaxNameBytes));
  FDM_ASSIGN_OR_RETURN(Transaction tx,
                       Transaction::Begin(impl_->db, Transaction::Kind::kImmediate));
  std::vector<RecoveredJob> found;
  {
    FDM_ASSIGN_OR_RETURN(Statement s, impl_->db.Prepare("SELECT id, state FROM jobs WHERE state IN "
                                                        "('slicing', 'printing') ORDER BY id"));
    while (true) {
      FDM_ASSIGN_OR_RETURN(bool row, s.Step());
      if (!row) break;
      const JobState from = StateOf(s.Text(1));
      found.push_back({s.Int(0), from,
                       from == JobState::kSlicing ? JobState::kQueued : JobState::kInterrupted});
    }
  }
  for (const RecoveredJob& r : found) {
    FDM_RETURN_IF_ERROR(impl_->Move(r.id, r.to,
                                    r.from == JobState::kSlicing
                                        ? "fdmd restarted while slicing: it is sliced again"
                                        : "fdmd restarted while printing: the machine decides "
                                          "whether it resumes",
                                    actor));
  }
  FDM_RETURN_IF_ERROR(tx.Commit());
  return found;
}

Result<std::string> JobStore::IntegrityCheck() {
  return impl_->db.QueryText("PRAGMA integrity_check");
}

}  // namespace fdm::jobstore
