// The job queue's front and its worker pool. The store is the only truth about jobs: the manager
// keeps in memory only what running work needs (the live record of each run on this server and its
// cancel token), validates and submits through the job kinds, claims queued jobs through the
// store, and wakes watchers on every change.
#ifndef XRL_SERVER_JOB_MANAGER_H_
#define XRL_SERVER_JOB_MANAGER_H_

#include <chrono>
#include <condition_variable>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "absl/status/statusor.h"
#include "core/util/cancel_token.h"
#include "server/admission.h"
#include "server/job.h"
#include "server/job_kind.h"
#include "server/job_store.h"

namespace xrl::server {

struct JobManagerOptions {
  // Worker threads, 1..64; 0 means one per core.
  int workers = 0;
  // Threads for coordinator kinds (pipelines), 1..64.
  int coordinators = 4;
  // Jobs waiting to run at most; Submit beyond it fails with RESOURCE_EXHAUSTED. 1..1000000.
  int max_queued = 1000;
  // Progress is persisted at most this often (state changes always are); watchers on this server
  // see every report at once.
  std::chrono::milliseconds persist_interval{1000};
  // Idle workers look at the queue at least this often (besides being woken by a submission or
  // a store event), and so do watchers of jobs that run on another server.
  std::chrono::milliseconds poll_interval{1000};
  // False for an api-only server: it serves RPCs and runs no job (no worker or coordinator).
  bool run_jobs = true;
  // How often this server renews the claims of its runs (and learns of cancellations made on
  // other servers); a third of the store's lease TTL.
  std::chrono::milliseconds renew_interval{10000};
  // How often a shared store's expired leases are reaped, and after how many claims a job whose
  // server keeps dying fails (1..100).
  std::chrono::milliseconds reap_interval{5000};
  int max_attempts = 3;
  // Resumable runs (training) save a checkpoint at most this often, so a job interrupted by a
  // crash or restart resumes from it instead of starting over; 0 disables checkpoints.
  std::chrono::milliseconds checkpoint_interval{30000};
  // What one submitted job may cost (Submit refuses more with RESOURCE_EXHAUSTED); a job whose
  // artifact passes admission.max_artifact_bytes ends FAILED with RESOURCE_EXHAUSTED, as does
  // one whose artifact the store cannot write (a full disk): either is recorded without an
  // artifact and never runs again.
  AdmissionLimits admission;

  absl::Status Validate() const;
};

// Thread-safe. Jobs that were QUEUED or RUNNING when the server stopped (or crashed) run again
// after Start(): from their last checkpoint if their kind takes them, else from the start.
class JobManager {
 public:
  // `store` and `kinds` must outlive the manager; kinds may still be added until Start().
  JobManager(JobStore* store, const JobKindRegistry* kinds, JobManagerOptions options);
  ~JobManager();
  JobManager(const JobManager&) = delete;
  JobManager& operator=(const JobManager&) = delete;

  // Re-queues unfinished jobs (a store owned by this server only; in a shared store the reaper
  // takes over runs whose server died) and starts the workers and the lease keeper.
  absl::Status Start();
  // Stops the workers; running jobs are interrupted and stay RUNNING in a store of this server's
  // own, so the next Start runs them again; in a shared store they are queued again at once for
  // any server. Idempotent; also done by the destructor.
  void Shutdown();

  // The spec as its kind validates it (defaults filled in, references checked).
  absl::StatusOr<ValidatedSpec> Validate(const v1::JobSpec& spec) const;
  // Validates and queues a job (`parent`: the id of the pipeline submitting it, or empty).
  // RESOURCE_EXHAUSTED when the queue is full.
  absl::StatusOr<JobRecord> Submit(const v1::JobSpec& spec, const std::string& parent = "");
  // Queues a spec that Validate() returned.
  absl::StatusOr<JobRecord> SubmitValidated(const ValidatedSpec& spec, const std::string& parent);
  // Records a job that finished outside the queue (an upload) as SUCCEEDED. `make_output` gets
  // the new id and returns the job's result and artifact, stored together; if it fails nothing
  // is stored.
  absl::StatusOr<JobRecord> AddFinished(
      const v1::JobSpec& spec,
      const std::function<absl::StatusOr<JobOutput>(const std::string& id)>& make_output);
  // INVALID_ARGUMENT for a malformed id, NOT_FOUND for an unknown one. Without `full`, the result
  // and metrics are left empty.
  absl::StatusOr<JobRecord> Get(const std::string& id, bool full = true) const;
  // A page of jobs, as the store filters and pages them, with live progress of running ones.
  absl::StatusOr<JobPage> List(const JobFilter& filter) const;
  // A queued job is cancelled at once; a running one is asked to stop (its run sees the token
  // within its polling interval; one running on another server sharing the store hears of it by
  // a store event, or at its next renewal). The request is stored with the job first, so it
  // survives a crash (the restart ends the job CANCELLED), and a run that ends successfully after
  // it was acknowledged still ends CANCELLED. FAILED_PRECONDITION ("too late") once the run's end
  // is being stored. A finished job is returned unchanged. UNAVAILABLE during shutdown.
  absl::StatusOr<JobRecord> Cancel(const std::string& id);
  // Removes a finished job that no other job refers to, and its artifact (see JobStore::Delete).
  absl::Status Delete(const std::string& id);
  // Waits until the job's version exceeds `after_version`, it is done, or `timeout` passes, and
  // returns it (full) as it is then.
  absl::StatusOr<JobRecord> WaitForChange(const std::string& id, int64_t after_version,
                                          std::chrono::milliseconds timeout) const;
  // A counter that increases with every change to any job made through this manager.
  int64_t ChangeCount() const;
  // Waits until ChangeCount() exceeds `after`, the manager stops, or `timeout` passes; returns
  // the count then.
  int64_t WaitForAnyChange(int64_t after, std::chrono::milliseconds timeout) const;

  // A pool's threads (compute workers, or the coordinators that run pipelines) and how many of
  // them run a job of this server now; both 0 on a server that runs no job (for /metrics).
  struct PoolUsage {
    int threads = 0;
    int busy = 0;
  };
  PoolUsage Usage(bool coordinator) const;

 private:
  // A run on this server.
  struct Live {
    JobRecord job;  // its latest state, newer than (or equal to) the store's
    std::shared_ptr<util::CancelToken> token;
    std::chrono::steady_clock::time_point last_persist;
    // The run has ended and its end is being recorded: readers go to the store.
    bool finishing = false;
    // A user asked to cancel it (a shutdown cancels the token too, but leaves the job to rerun).
    bool cancel_requested = false;
    // Its claim was lost (another run replaced it): it stops and its result is not recorded.
    bool lease_lost = false;
  };

  // Pool 0 runs compute kinds, pool 1 coordinator kinds.
  void WorkerLoop(int pool);
  void RunClaimed(std::shared_ptr<util::CancelToken> token, JobRecord job);
  void Report(const std::string& id, double progress, const v1::JobMetrics& metrics);
  // Gives a run of job `id` its checkpoint and the hooks to save more (checkpoints on).
  void AttachCheckpoints(const std::string& id, int64_t epoch, JobContext* context);
  // Logs a failed claim (rate-limited) or the recovery after failed ones. Requires mu_.
  void NoteClaimLocked(const absl::Status& status);
  // Wakes watchers and idle workers of `pool` (-1: none). Requires mu_.
  void NotifyLocked(int pool);
  // A change made by another server (a store event).
  void OnStoreEvent(const JobEvent& event);
  // Renews the claims of this server's runs and reaps expired leases, until stopping.
  void KeeperLoop();
  void RenewLiveRuns();

  JobStore* const store_;
  const JobKindRegistry* const kinds_;
  const JobManagerOptions options_;
  const std::string owner_;                 // this manager's name in claims
  std::vector<std::string> pool_kinds_[2];  // fixed once Start() runs

  mutable std::mutex mu_;
  std::condition_variable work_cv_[2];
  mutable std::condition_variable change_cv_;
  std::map<std::string, Live> live_;  // guarded by mu_
  int64_t submissions_[2] = {0, 0};   // guarded by mu_; wakes idle workers
  int64_t changes_ = 0;               // guarded by mu_
  bool stopping_ = false;             // guarded by mu_
  // Failed claims in a row, those not logged since the last report, and when that was; all
  // guarded by mu_.
  int64_t claim_failures_ = 0;
  int64_t claim_failures_unlogged_ = 0;
  std::chrono::steady_clock::time_point last_claim_log_;
  std::condition_variable keeper_cv_;
  std::vector<std::thread> workers_;
  std::thread keeper_;
};

}  // namespace xrl::server

#endif  // XRL_SERVER_JOB_MANAGER_H_
