// JobStore: fdmd's durable job queue, one SQLite file (`jobs.sqlite`) and the `parts/` folder in
// the state directory. Jobs, their parts, every state change (an event row written in the same
// transaction as the change), the per-machine plate state and the checkpoints the machines
// report. Each change is one transaction with synchronous commits in WAL mode, so a process
// killed at any point (kill -9, power) leaves the store as it was after the last change that
// returned: nothing returned is lost, nothing is half written.
//
// Opening creates the state directory, the folder and the database as needed, refuses another
// program's SQLite file (DataError) and a schema newer than this program (FailedPrecondition),
// and migrates an older one. Foreign keys are on.
//
// Failures are Status: InvalidArgument for a parameter outside its range (a priority, a method,
// an empty actor), DataError or OutOfRange for part data, NotFound for an unknown job or part,
// FailedPrecondition for a transition the table (job_state.h) does not allow (the message names
// the job, its state and the state asked for) and for a checkpoint of a job that is not
// printing, paused or interrupted, Unavailable when another writer held the file past the busy
// timeout. A refused change writes nothing.
//
// Thread-safety: one JobStore is one connection, for one thread at a time. Other processes and
// threads may open their own on the same state directory.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "fdm/common/result.h"
#include "fdm/jobstore/job_record.h"
#include "fdm/jobstore/part_store.h"

namespace fdm::jobstore {

inline constexpr int kJobStoreSchemaVersion = 1;
inline constexpr size_t kMaxListLimit = 1000;

// What a returned commit survives.
enum class Durability {
  // synchronous = FULL: a commit is on disk when it returns; survives power loss and reboot.
  kPowerLoss,
  // synchronous = NORMAL: survives the process being killed; a power loss or an OS crash may
  // lose the last commits (never corrupts the file). About ten times the checkpoint rate.
  kProcessCrash,
};

struct JobStoreOptions {
  Durability durability = Durability::kPowerLoss;
  // Milliseconds since the Unix epoch; the system clock when empty.
  std::function<int64_t()> clock;
  // The bound on all of one job's parts together (the configuration's queue.max_parts_mib).
  uint64_t max_parts_bytes = uint64_t{256} << 20;
  int busy_timeout_ms = 5000;
};

// Which jobs List returns: newest first, `limit` at a time.
struct ListQuery {
  std::vector<JobState> states;  // empty: every state
  std::optional<std::string> machine;
  size_t limit = 100;  // 1 to kMaxListLimit
  // Only jobs with an id below this: the `next_before` of the previous page.
  std::optional<JobId> before;
};

struct ListPage {
  std::vector<JobRecord> jobs;
  std::optional<JobId> next_before;  // set when more jobs may follow
};

// What a machine should do next.
struct NextRunnable {
  std::optional<JobRecord> job;            // the ready job to start now
  std::optional<JobId> busy_with;          // the machine's printing, paused or interrupted job
  bool waiting_for_plate = false;          // a job is ready but the plate is not confirmed clear
  std::optional<int64_t> wake_at_unix_ms;  // the earliest start time of a ready job not yet due
};

// What crash recovery changed: one job and its transition.
struct RecoveredJob {
  JobId id = 0;
  JobState from = JobState::kQueued;
  JobState to = JobState::kQueued;
};

class JobStore {
 public:
  static Result<JobStore> Open(const std::string& state_directory,
                               const JobStoreOptions& options = {});

  JobStore(JobStore&&) noexcept;
  JobStore& operator=(JobStore&&) noexcept;
  ~JobStore();

  // Stores a part's bytes in `parts/` (part_store.h) and records it. The returned hash is what
  // NewJob::parts name.
  Result<StoredPart> StorePart(std::string_view bytes);
  // The stored part `hash`, or none when no part of that hash is recorded.
  Result<std::optional<StoredPart>> FindPart(std::string_view hash);

  // Records a new job, queued, with its submission event. Its parts must be stored; their total
  // size is bounded by max_parts_bytes (OutOfRange).
  Result<JobId> Submit(const NewJob& job, std::string_view actor);

  // Moves job `id` to `to`, recording the event (`reason`; the transition's meaning when empty).
  // Entering printing marks the machine's plate as not clear.
  Status Transition(JobId id, JobState to, std::string_view reason, std::string_view actor);

  // Records the last command the machine executed, in z step `z_step`. Any order is accepted:
  // the latest report wins (a resumed build reports lower indices again). FailedPrecondition
  // unless the job is printing, paused or interrupted (a machine that kept building while fdmd
  // was down reports what it executed before the job resumes).
  Status RecordCheckpoint(JobId id, uint64_t command_index, uint32_t z_step);

  Result<ListPage> List(const ListQuery& query);
  Result<JobDetail> Show(JobId id);
  // How many jobs are in each state: every state of kAllJobStates, in that order, 0 included.
  Result<std::vector<std::pair<JobState, int64_t>>> CountByState();

  // Removes a done, failed or cancelled job with its part list, events and checkpoints, in one
  // transaction (FailedPrecondition naming its state for any other job, NotFound for an unknown
  // one). The stored parts stay: other jobs may name them, and a part uploaded a moment ago may
  // be about to be named by a new job.
  Status Delete(JobId id);

  // The ready job `machine` should start: the highest priority, then the oldest, among those
  // whose start time has come; none while the machine has a printing, paused or interrupted job,
  // or (with `require_plate_clear`) until the plate is confirmed clear.
  Result<NextRunnable> Next(std::string_view machine, bool require_plate_clear);

  // The operator (or the machine) says the plate of `machine` is clear. A machine never
  // confirmed counts as not clear.
  Status ConfirmPlateClear(std::string_view machine, std::string_view actor);
  // Something was built on the plate of `machine` outside a job (a drive program, a test road):
  // it is not clear until confirmed again.
  Status MarkPlateOccupied(std::string_view machine, std::string_view actor);
  Result<bool> PlateClear(std::string_view machine);

  // The rule at startup, one transaction: a slicing job goes back to queued (slicing is redone
  // from the stored parts; nothing reached a machine); a printing job becomes interrupted (the
  // machine may have built part of it: reconnecting decides whether it resumes). Paused,
  // ready and queued jobs stay as they are.
  Result<std::vector<RecoveredJob>> RecoverAfterRestart(std::string_view actor);

  // PRAGMA integrity_check: "ok", or SQLite's list of problems.
  Result<std::string> IntegrityCheck();

  const std::string& database_path() const;
  const PartStore& parts() const;

 private:
  struct Impl;
  explicit JobStore(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace fdm::jobstore
