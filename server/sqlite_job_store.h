// The embedded job store: one SQLite database file (WAL journal, synchronous=FULL: a committed
// write survives a crash or power loss), owned by one xrld.
#ifndef XRL_SERVER_SQLITE_JOB_STORE_H_
#define XRL_SERVER_SQLITE_JOB_STORE_H_

#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "server/job_store.h"
#include "server/local_artifact_store.h"

struct sqlite3;

namespace xrl::server {

// Thread-safe: one connection guarded by a mutex, so every method is serialised.
class SqliteJobStore final : public JobStore {
 public:
  // The schema this binary writes; recorded in the schema_version table.
  static constexpr int kSchemaVersion = 2;

  // Opens or creates the database at `path` and its schema. FAILED_PRECONDITION for a database
  // written by another schema (an older xrld's untyped records, or a newer xrld). Artifacts of
  // finished jobs are written to `artifacts` (not owned; must outlive the store; null: a store
  // that refuses artifacts, for tests).
  static absl::StatusOr<std::unique_ptr<SqliteJobStore>> Open(const std::string& path,
                                                              const LocalArtifactStore* artifacts);
  ~SqliteJobStore() override;

  // One row of jobs.db as ScanReadOnly found it; `problem` says why it cannot be read (OK when
  // it can, and then `state` is its state).
  struct RowCheck {
    std::string id;
    JobKindId kind = JobKindId::kTrain;  // when `problem` is OK
    v1::JobState state = v1::JOB_STATE_UNSPECIFIED;
    absl::Status problem;
  };
  // Every row of the database at `path` in submission order, read without changing anything: the
  // file is opened read-only (immutable when no WAL file exists), no schema is made and nothing is
  // quarantined (for xrld --check). FAILED_PRECONDITION for another schema version; INTERNAL when
  // the file cannot be read as a database.
  static absl::StatusOr<std::vector<RowCheck>> ScanReadOnly(const std::string& path);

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
  absl::Status Delete(const std::string& id) override;
  absl::Status PutEnv(const StoredEnv& env) override;
  absl::Status DeleteEnv(const std::string& id) override;
  absl::StatusOr<std::vector<StoredEnv>> ListEnvs() override;
  absl::Status SaveCheckpoint(const std::string& id, int64_t epoch,
                              const std::string& bytes) override;
  absl::StatusOr<std::optional<std::string>> LoadCheckpoint(const std::string& id) override;

 private:
  SqliteJobStore(sqlite3* db, const LocalArtifactStore* artifacts)
      : db_(db), artifacts_(artifacts) {}
  absl::Status WriteArtifact(const std::string& id, const std::optional<std::string>& artifact);
  absl::Status Exec(const char* sql);
  absl::Status MigrateLocked();
  // Marks every unfinished row that cannot be read FAILED with DATA_LOSS (logged), so one bad
  // row neither stops the server nor gets run.
  absl::Status QuarantineLocked();
  absl::StatusOr<JobRecord> GetLocked(const std::string& id, bool full);
  // Removes job `id`'s checkpoint (inside the caller's transaction).
  absl::Status DeleteCheckpointLocked(const std::string& id);
  // Removes job `id`'s cancel request, if any (inside the caller's transaction).
  absl::Status DeleteCancelRequestLocked(const std::string& id);

  std::mutex mu_;
  sqlite3* db_;  // owned; guarded by mu_
  const LocalArtifactStore* const artifacts_;
};

}  // namespace xrl::server

#endif  // XRL_SERVER_SQLITE_JOB_STORE_H_
