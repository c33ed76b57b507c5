// Durable storage of jobs and the queue they wait in: the only truth about jobs. The manager
// reads and writes jobs through this interface only, so a store shared by several servers (with
// leases) can replace the embedded one without touching the manager's logic.
#ifndef XRL_SERVER_JOB_STORE_H_
#define XRL_SERVER_JOB_STORE_H_

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "server/job.h"

namespace xrl::server {

// Which jobs a List returns, in submission order.
struct JobFilter {
  std::optional<JobKindId> kind;                   // nullopt: any
  v1::JobState state = v1::JOB_STATE_UNSPECIFIED;  // unspecified: any
  std::string parent;                              // empty: any
  int64_t after_sequence = 0;  // only jobs submitted after this one (a page token)
  int limit = 100;             // at most this many, >= 1
  // With results and metrics (JOB_VIEW_FULL); else they are left empty.
  bool full = false;
  // A page ends early once its stored size passes this many bytes (it holds at least one job).
  size_t max_bytes = 4u << 20;
};

struct JobPage {
  std::vector<JobRecord> jobs;
  // The sequence to continue after, or 0 when no further job matches.
  int64_t next_after = 0;
};

// A change to a job made through another server sharing the store (JobStore::SetListener).
struct JobEvent {
  enum class Kind {
    kQueued,     // a job was queued: idle workers look at the queue
    kChanged,    // state, progress or result changed: watchers re-read it
    kCancelled,  // a user asked to cancel it while it runs: its run stops
  };
  Kind kind = Kind::kChanged;
  std::string job_id;
};

// An environment registered at run time (EnvironmentService.AddEnv), shared by every server of
// the store.
struct StoredEnv {
  std::string id;          // e.g. "MyEnv-v0"; the key
  std::string target;      // HOST:PORT of its provider
  std::string ppo_preset;  // built-in id whose PPO preset it trains with; empty: the default
  // Its provider's xrl.v1.DescribeEnvResponse, serialized, as read at registration.
  std::string description;
  int64_t create_time_ms = 0;  // Unix ms of the (last) registration
};

// Implementations are thread-safe, and every method is one transaction.
//
// Execution contract: a job may run more than once (a server that lost its lease, crashed or was
// partitioned is replaced), but only one run commits: every write of a run names its lease epoch,
// and a write whose epoch is no longer the job's changes nothing and returns ABORTED. Jobs are
// deterministic (same spec, same result), so at-least-once execution with an exactly-once commit
// gives every job one result.
class JobStore {
 public:
  virtual ~JobStore() = default;

  // Stores a new job (QUEUED, or already finished for an upload) and assigns its sequence; fills
  // `job.sequence` and returns the record as stored. A finished job (an upload) brings its
  // `artifact`, stored in the same transaction; a queued one has none. `refs` are the ids of the
  // jobs whose artifacts it reads: each must exist and have SUCCEEDED (else FAILED_PRECONDITION),
  // and none can be deleted while this job exists. RESOURCE_EXHAUSTED when it is QUEUED and
  // `max_queued` jobs already are; ALREADY_EXISTS for a taken id.
  virtual absl::StatusOr<JobRecord> Insert(JobRecord job, const std::vector<std::string>& refs,
                                           int max_queued,
                                           const std::optional<std::string>& artifact) = 0;
  // NOT_FOUND if there is no such job.
  virtual absl::StatusOr<JobRecord> Get(const std::string& id, bool full) = 0;
  virtual absl::StatusOr<JobPage> List(const JobFilter& filter) = 0;

  // The queue. Claims the oldest QUEUED job whose kind is one of `kinds` for `owner`: it becomes
  // RUNNING with start_time_ms now, its lease_epoch incremented (and, in a shared store, a lease
  // that expires unless renewed); nullopt when none waits.
  virtual absl::StatusOr<std::optional<JobRecord>> ClaimNext(const std::vector<std::string>& kinds,
                                                             const std::string& owner) = 0;
  // Extends the claim of run `epoch`; ABORTED when the job is no longer that run's (re-claimed,
  // deleted, or finished), and the run must then stop. True when a user asked (on any server) to
  // cancel the job.
  virtual absl::StatusOr<bool> Renew(const std::string& id, int64_t epoch) = 0;
  // Records run `epoch`'s progress (progress, metrics, version); ABORTED as for Renew.
  virtual absl::Status SaveProgress(const JobRecord& job, int64_t epoch) = 0;
  // Records run `epoch`'s end: state, result or error, end time, progress, metrics, version, and
  // the artifact of a SUCCEEDED job, all in one transaction. ABORTED as for Renew (nothing is
  // written then).
  virtual absl::Status Finish(const JobRecord& job, int64_t epoch,
                              const std::optional<std::string>& artifact) = 0;
  // Checkpoints of resumable runs (training): at most one per job, the latest a run saved. Save
  // replaces it; ABORTED as for Renew (nothing is written then). Load returns nullopt when there
  // is none and DATA_LOSS when its bytes no longer match the checksum stored with them. A
  // checkpoint survives RequeueRunning and expired leases (the next run resumes from it) and goes
  // with the job's Finish and Delete.
  virtual absl::Status SaveCheckpoint(const std::string& id, int64_t epoch,
                                      const std::string& bytes) = 0;
  virtual absl::StatusOr<std::optional<std::string>> LoadCheckpoint(const std::string& id) = 0;

  // A QUEUED job becomes CANCELLED (end time now, version + 1). A RUNNING one is marked for
  // cancellation, durably (its run learns it from Renew or, in a shared store, a kCancelled
  // event; in a store owned by one server the caller also stops the run itself): if its server
  // dies before the run ends, the job ends CANCELLED (RequeueRunning, ReapExpired, Release)
  // instead of running again. A finished one is left as it is. Returns the job as it is
  // afterwards; NOT_FOUND if there is no such job.
  virtual absl::StatusOr<JobRecord> Cancel(const std::string& id) = 0;
  // For a store owned by one server, as at a restart after a stop or crash: every RUNNING job
  // marked for cancellation becomes CANCELLED (end time now, its checkpoint dropped), every other
  // RUNNING job goes back to QUEUED (progress and metrics cleared). Returns how many were
  // re-queued.
  virtual absl::StatusOr<int> RequeueRunning() = 0;
  // For a shared store: RUNNING jobs whose lease expired (their server died, paused or lost the
  // database) go back to QUEUED after a back-off, or to FAILED once they have been claimed
  // `max_attempts` times, or to CANCELLED when marked for cancellation. Returns how many
  // changed. A store owned by one server has no leases.
  virtual absl::StatusOr<int> ReapExpired(int /*max_attempts*/) { return 0; }
  // For a shared store: run `epoch`, interrupted by its server's orderly shutdown, goes back to
  // QUEUED at once (CANCELLED when marked for cancellation), and the claim does not count as an
  // attempt. ABORTED as for Renew.
  virtual absl::Status Release(const std::string& /*id*/, int64_t /*epoch*/) {
    return absl::OkStatus();
  }

  // True when several servers share the store (leases, reaper, events); false when one server owns
  // it (RequeueRunning at start).
  virtual bool shared() const { return false; }
  // OK while the store can be reached; UNAVAILABLE otherwise.
  virtual absl::Status Ping() { return absl::OkStatus(); }
  // Calls `listener` (on a store thread) for changes made by other servers. Set once, before use.
  virtual void SetListener(std::function<void(const JobEvent&)> /*listener*/) {}

  // Deletes a finished job that no other job refers to: FAILED_PRECONDITION while it is queued or
  // running or another job refers to it, NOT_FOUND if there is none. Its artifact goes in the
  // same transaction: if it cannot be removed, nothing is deleted and that error is returned.
  virtual absl::Status Delete(const std::string& id) = 0;

  // Registered environments. PutEnv adds or replaces `env.id`; DeleteEnv gives NOT_FOUND if there
  // is none; ListEnvs returns them ordered by id. The defaults (for stores that keep none) are
  // UNIMPLEMENTED.
  virtual absl::Status PutEnv(const StoredEnv& /*env*/) {
    return absl::UnimplementedError("this job store keeps no environments");
  }
  virtual absl::Status DeleteEnv(const std::string& /*id*/) {
    return absl::UnimplementedError("this job store keeps no environments");
  }
  virtual absl::StatusOr<std::vector<StoredEnv>> ListEnvs() {
    return absl::UnimplementedError("this job store keeps no environments");
  }
};

}  // namespace xrl::server

#endif  // XRL_SERVER_JOB_STORE_H_
