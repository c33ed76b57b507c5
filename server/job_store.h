// Durable storage of job records. Implementations must be thread-safe.
#ifndef XRL_SERVER_JOB_STORE_H_
#define XRL_SERVER_JOB_STORE_H_

#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "server/job.h"

struct sqlite3;

namespace xrl::server {

class JobStore {
 public:
  virtual ~JobStore() = default;
  // Inserts the record, or replaces the one with the same id; durable when it returns OK.
  virtual absl::Status Put(const JobRecord& job) = 0;
  // NotFoundError if there is no such job.
  virtual absl::StatusOr<JobRecord> Get(const std::string& id) = 0;
  // Every job, in submission order (sequence).
  virtual absl::StatusOr<std::vector<JobRecord>> List() = 0;
  // NotFoundError if there is no such job.
  virtual absl::Status Delete(const std::string& id) = 0;
};

// Jobs in an SQLite database file (WAL journal, synchronous=FULL: a committed Put survives a crash
// or power loss). One connection guarded by a mutex.
class SqliteJobStore final : public JobStore {
 public:
  // Opens or creates the database at `path` and its schema.
  static absl::StatusOr<std::unique_ptr<SqliteJobStore>> Open(const std::string& path);
  ~SqliteJobStore() override;

  absl::Status Put(const JobRecord& job) override;
  absl::StatusOr<JobRecord> Get(const std::string& id) override;
  absl::StatusOr<std::vector<JobRecord>> List() override;
  absl::Status Delete(const std::string& id) override;

 private:
  explicit SqliteJobStore(sqlite3* db) : db_(db) {}
  absl::Status Exec(const char* sql);

  std::mutex mu_;
  sqlite3* db_;  // owned; guarded by mu_
};

}  // namespace xrl::server

#endif  // XRL_SERVER_JOB_STORE_H_
