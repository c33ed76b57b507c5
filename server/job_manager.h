// The job queue and its worker pool: runs submitted jobs in submission order on a bounded number
// of workers, persists every state change, supports cancellation and watching.
#ifndef XRL_SERVER_JOB_MANAGER_H_
#define XRL_SERVER_JOB_MANAGER_H_

#include <chrono>
#include <condition_variable>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "absl/status/statusor.h"
#include "core/util/cancel_token.h"
#include "server/job.h"
#include "server/job_store.h"

namespace xrl::server {

// What a runner gets: the cancel token to poll (return CancelledError once it is set) and a
// progress reporter (fraction 0..1 and kind-specific metrics; cheap, call it as often as useful).
struct JobContext {
  const util::CancelToken& cancel;
  std::function<void(double progress, const nlohmann::json& metrics)> report;
};

// Runs one job of its kind on a worker thread and returns the job's result.
using JobRunner =
    std::function<absl::StatusOr<nlohmann::json>(const JobRecord& job, JobContext& context)>;

struct JobManagerOptions {
  // Worker threads, 1..64; 0 means one per core.
  int workers = 0;
  // Kinds that only coordinate other jobs (pipelines): they run on their own threads, up to
  // `coordinators` at once (1..64), so waiting for their children never takes a worker.
  std::set<std::string> coordinator_kinds = {"pipeline"};
  int coordinators = 4;
  // Jobs waiting to run at most; Submit beyond it fails with RESOURCE_EXHAUSTED. 1..1000000.
  int max_queued = 1000;
  // Progress is persisted at most this often (state changes always are).
  std::chrono::milliseconds persist_interval{1000};

  absl::Status Validate() const;
};

// Thread-safe. Jobs that were QUEUED or RUNNING when the server stopped (or crashed) run again
// from the start after Start().
class JobManager {
 public:
  // `store` must outlive the manager; `runners` maps each job kind to its runner.
  JobManager(JobStore* store, std::map<std::string, JobRunner> runners, JobManagerOptions options);
  ~JobManager();
  JobManager(const JobManager&) = delete;
  JobManager& operator=(const JobManager&) = delete;

  // Adds a runner for `kind`; only before Start(). For runners that need the manager itself.
  void AddRunner(const std::string& kind, JobRunner runner);
  // Loads the stored jobs, re-queues unfinished ones and starts the workers.
  absl::Status Start();
  // Stops the workers; running jobs are interrupted and stay RUNNING in the store, so the next
  // Start runs them again. Idempotent; also done by the destructor.
  void Shutdown();

  // Queues a job (`parent`: the id of the pipeline submitting it, or empty). INVALID_ARGUMENT
  // for an unknown kind, RESOURCE_EXHAUSTED when the queue is full.
  absl::StatusOr<JobRecord> Submit(const std::string& kind, const nlohmann::json& spec,
                                   const std::string& parent = "");
  // Records a job that finished outside the queue (an upload) as SUCCEEDED. `make_artifact` gets
  // the new id, writes the artifact and returns the job's result; if it fails nothing is stored.
  absl::StatusOr<JobRecord> AddFinished(
      const std::string& kind, const nlohmann::json& spec,
      const std::function<absl::StatusOr<nlohmann::json>(const std::string& id)>& make_artifact);
  // INVALID_ARGUMENT for a malformed id, NOT_FOUND for an unknown one.
  absl::StatusOr<JobRecord> Get(const std::string& id) const;
  // Every job in submission order.
  std::vector<JobRecord> List() const;
  // A queued job is cancelled at once; a running one is asked to stop (its runner sees the
  // token within its polling interval). Cancelling a finished job changes nothing.
  absl::StatusOr<JobRecord> Cancel(const std::string& id);
  // Removes a finished job; FAILED_PRECONDITION while it is queued or running.
  absl::Status Delete(const std::string& id);
  // Waits until the job's version exceeds `after_version`, it is done, or `timeout` passes, and
  // returns it as it is then.
  absl::StatusOr<JobRecord> WaitForChange(const std::string& id, int64_t after_version,
                                          std::chrono::milliseconds timeout) const;
  // A counter that increases with every change to any job.
  int64_t ChangeCount() const;
  // Waits until ChangeCount() exceeds `after`, the manager stops, or `timeout` passes; returns
  // the count then.
  int64_t WaitForAnyChange(int64_t after, std::chrono::milliseconds timeout) const;

 private:
  // Pool 0 runs compute jobs, pool 1 coordinator jobs.
  void WorkerLoop(int pool);
  int PoolOf(const std::string& kind) const { return options_.coordinator_kinds.contains(kind); }
  // Records a change: bumps the version, persists (always when `force`, else throttled) and wakes
  // watchers. Requires mu_.
  absl::Status CommitLocked(JobRecord& job, bool force);
  absl::StatusOr<JobRecord*> FindLocked(const std::string& id);

  JobStore* const store_;
  std::map<std::string, JobRunner> runners_;  // fixed once Start() runs
  const JobManagerOptions options_;

  mutable std::mutex mu_;
  std::condition_variable work_cv_[2];
  mutable std::condition_variable change_cv_;
  std::map<std::string, JobRecord> jobs_;                                      // guarded by mu_
  std::deque<std::string> queue_[2];                                           // guarded by mu_
  std::map<std::string, std::shared_ptr<util::CancelToken>> running_;          // guarded by mu_
  std::map<std::string, std::chrono::steady_clock::time_point> last_persist_;  // guarded by mu_
  int64_t next_sequence_ = 1;                                                  // guarded by mu_
  int64_t changes_ = 0;                                                        // guarded by mu_
  bool stopping_ = false;                                                      // guarded by mu_
  std::vector<std::thread> workers_;
};

}  // namespace xrl::server

#endif  // XRL_SERVER_JOB_MANAGER_H_
