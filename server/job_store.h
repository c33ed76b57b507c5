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
  std::string kind;                                // empty: any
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

// Implementations are thread-safe, and every method is one transaction.
class JobStore {
 public:
  virtual ~JobStore() = default;

  // Stores a new job (QUEUED, or already finished for an upload) and assigns its sequence; fills
  // `job.sequence` and returns the record as stored. `refs` are the ids of the jobs whose
  // artifacts it reads: each must exist and have SUCCEEDED (else FAILED_PRECONDITION), and none
  // can be deleted while this job exists. RESOURCE_EXHAUSTED when it is QUEUED and `max_queued`
  // jobs already are; ALREADY_EXISTS for a taken id.
  virtual absl::StatusOr<JobRecord> Insert(JobRecord job, const std::vector<std::string>& refs,
                                           int max_queued) = 0;
  // NOT_FOUND if there is no such job.
  virtual absl::StatusOr<JobRecord> Get(const std::string& id, bool full) = 0;
  virtual absl::StatusOr<JobPage> List(const JobFilter& filter) = 0;

  // The queue. Claims the oldest QUEUED job whose kind is one of `kinds` for `owner`: it becomes
  // RUNNING with start_time_ms now, its lease_epoch incremented; nullopt when none waits.
  virtual absl::StatusOr<std::optional<JobRecord>> ClaimNext(const std::vector<std::string>& kinds,
                                                             const std::string& owner) = 0;
  // Extends the claim of run `epoch`; ABORTED when the job is no longer that run's (re-claimed,
  // deleted, or finished), and the run must then stop.
  virtual absl::Status Renew(const std::string& id, int64_t epoch) = 0;
  // Records run `epoch`'s progress (progress, metrics, version); ABORTED as for Renew.
  virtual absl::Status SaveProgress(const JobRecord& job, int64_t epoch) = 0;
  // Records run `epoch`'s end: state, result or error, end time, progress, metrics, version.
  // ABORTED as for Renew.
  virtual absl::Status Finish(const JobRecord& job, int64_t epoch) = 0;
  // A QUEUED job becomes CANCELLED (end time now, version + 1); any other is left as it is.
  // Returns the job as it is afterwards; NOT_FOUND if there is no such job.
  virtual absl::StatusOr<JobRecord> CancelIfQueued(const std::string& id) = 0;
  // For a store owned by one server: every RUNNING job back to QUEUED (progress and metrics
  // cleared), as at a restart after a stop or crash. Returns how many.
  virtual absl::StatusOr<int> RequeueRunning() = 0;

  // Deletes a finished job that no other job refers to: FAILED_PRECONDITION while it is queued or
  // running or another job refers to it, NOT_FOUND if there is none. `remove_artifact` runs
  // inside the transaction: if it fails, nothing is deleted and its error is returned.
  virtual absl::Status Delete(const std::string& id,
                              const std::function<absl::Status()>& remove_artifact) = 0;
};

}  // namespace xrl::server

#endif  // XRL_SERVER_JOB_STORE_H_
