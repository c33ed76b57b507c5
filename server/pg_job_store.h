// The shared job store: jobs, the queue and artifacts in one PostgreSQL database that any number
// of xrld replicas use at once. Patterns of the mature PostgreSQL queues (River, graphile-worker,
// Solid Queue): claims with FOR UPDATE SKIP LOCKED; leases timed by the database's now(), never a
// replica's clock; a fencing lease_epoch on every write of a run; a reaper for expired leases
// with attempts and back-off; pg_notify in the same transaction as each change, so replicas learn
// of new work, progress and cancellations at once.
#ifndef XRL_SERVER_PG_JOB_STORE_H_
#define XRL_SERVER_PG_JOB_STORE_H_

#include <atomic>
#include <chrono>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "server/artifact_store.h"
#include "server/data_dir_check.h"
#include "server/job_store.h"
#include "server/pg_connection.h"

namespace xrl::server {

struct PgStoreOptions {
  PgTarget target;
  // A claim lapses unless renewed within this long (the manager renews every third of it).
  std::chrono::milliseconds lease_ttl{30000};
  // A re-queued job waits attempt x this long before it may be claimed again.
  std::chrono::milliseconds retry_backoff{1000};
  // Connections for queries (the LISTEN connection is extra). 1..64.
  int pool_size = 4;

  absl::Status Validate() const;
};

// Thread-safe.
class PgJobStore final : public JobStore {
 public:
  // The schema this binary writes; recorded in the schema_version table.
  static constexpr int kSchemaVersion = 1;
  // The notification channel; payloads are "<queued|changed|cancel>:<job id>".
  static constexpr char kChannel[] = "xrl_jobs";

  // Connects, creates or checks the schema (under an advisory lock, so replicas starting together
  // migrate once) and starts listening. FAILED_PRECONDITION for a database written by a newer
  // schema; UNAVAILABLE when the database cannot be reached.
  static absl::StatusOr<std::unique_ptr<PgJobStore>> Open(PgStoreOptions options);
  // xrld --check --store: reads the store in one READ ONLY transaction (no schema made, nothing
  // changed) and reports, as CheckDataDir does, every row that does not parse, every SUCCEEDED
  // job without its artifact or whose artifact's bytes do not match its SHA-256 key, and every
  // artifact no job refers to. UNAVAILABLE when the database cannot be reached.
  static absl::StatusOr<DataDirReport> CheckReadOnly(const PgTarget& target);
  ~PgJobStore() override;

  absl::StatusOr<JobRecord> Insert(JobRecord job, const std::vector<std::string>& refs,
                                   int max_queued,
                                   const std::optional<std::string>& artifact) override;
  absl::StatusOr<JobRecord> Get(const std::string& id, bool full) override;
  absl::StatusOr<JobPage> List(const JobFilter& filter) override;
  absl::StatusOr<std::optional<JobRecord>> ClaimNext(const std::vector<std::string>& kinds,
                                                     const std::string& owner) override;
  absl::StatusOr<bool> Renew(const std::string& id, int64_t epoch) override;
  absl::Status SaveProgress(const JobRecord& job, int64_t epoch) override;
  absl::Status Finish(const JobRecord& job, int64_t epoch,
                      const std::optional<std::string>& artifact) override;
  absl::StatusOr<JobRecord> Cancel(const std::string& id) override;
  absl::StatusOr<int> RequeueRunning() override;
  absl::StatusOr<int> ReapExpired(int max_attempts) override;
  absl::Status Release(const std::string& id, int64_t epoch) override;
  absl::Status Delete(const std::string& id) override;
  absl::Status PutEnv(const StoredEnv& env) override;
  absl::Status DeleteEnv(const std::string& id) override;
  absl::StatusOr<std::vector<StoredEnv>> ListEnvs() override;
  absl::Status SaveCheckpoint(const std::string& id, int64_t epoch,
                              const std::string& bytes) override;
  absl::StatusOr<std::optional<std::string>> LoadCheckpoint(const std::string& id) override;
  bool shared() const override { return true; }
  absl::Status Ping() override;
  void SetListener(std::function<void(const JobEvent&)> listener) override;

  // Artifacts, read from the same database (content-addressed by SHA-256; written by Finish and
  // Insert). Lives as long as the store.
  const ArtifactStore* artifacts() const { return artifacts_.get(); }
  const PgStoreOptions& options() const { return options_; }

 private:
  explicit PgJobStore(PgStoreOptions options);
  absl::Status Migrate();
  // A connection that LISTENs on kChannel.
  absl::StatusOr<std::unique_ptr<PgConnection>> Listen() const;
  // Delivers notifications from `conn` (re-established when it breaks) until stop_.
  void ListenLoop(std::shared_ptr<PgConnection> conn);

  const PgStoreOptions options_;
  mutable PgPool pool_;
  std::unique_ptr<ArtifactStore> artifacts_;
  std::mutex listener_mu_;
  std::function<void(const JobEvent&)> listener_;  // guarded by listener_mu_
  std::atomic<bool> stop_{false};
  std::thread listen_thread_;
};

}  // namespace xrl::server

#endif  // XRL_SERVER_PG_JOB_STORE_H_
