#include "server/job_store.h"

#include <sqlite3.h>

#include "absl/strings/str_cat.h"

namespace xrl::server {
namespace {

// Finalises a statement when it goes out of scope.
class Statement {
 public:
  Statement(sqlite3* db, const char* sql) {
    rc_ = sqlite3_prepare_v2(db, sql, -1, &stmt_, nullptr);
  }
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  bool ok() const { return rc_ == SQLITE_OK; }
  sqlite3_stmt* get() { return stmt_; }

 private:
  sqlite3_stmt* stmt_ = nullptr;
  int rc_;
};

absl::Status SqlError(sqlite3* db, const std::string& what) {
  return absl::InternalError(absl::StrCat("job store: ", what, ": ", sqlite3_errmsg(db)));
}

absl::StatusOr<JobRecord> RowToJob(sqlite3_stmt* stmt) {
  const unsigned char* text = sqlite3_column_text(stmt, 0);
  const nlohmann::json j = nlohmann::json::parse(reinterpret_cast<const char*>(text), nullptr,
                                                 /*allow_exceptions=*/false);
  if (j.is_discarded()) return absl::DataLossError("job store: a record is not valid JSON");
  return JobFromJson(j);
}

}  // namespace

absl::StatusOr<std::unique_ptr<SqliteJobStore>> SqliteJobStore::Open(const std::string& path) {
  sqlite3* db = nullptr;
  const int rc =
      sqlite3_open_v2(path.c_str(), &db,
                      SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_FULLMUTEX, nullptr);
  if (rc != SQLITE_OK) {
    const std::string message = db != nullptr ? sqlite3_errmsg(db) : "out of memory";
    sqlite3_close(db);
    return absl::InternalError(absl::StrCat("cannot open job database '", path, "': ", message));
  }
  std::unique_ptr<SqliteJobStore> store(new SqliteJobStore(db));
  for (const char* sql : {"PRAGMA journal_mode=WAL;", "PRAGMA synchronous=FULL;",
                          "CREATE TABLE IF NOT EXISTS jobs (id TEXT PRIMARY KEY, seq INTEGER NOT "
                          "NULL, record TEXT NOT NULL);",
                          "CREATE INDEX IF NOT EXISTS jobs_seq ON jobs(seq);"}) {
    if (absl::Status s = store->Exec(sql); !s.ok()) return s;
  }
  return store;
}

SqliteJobStore::~SqliteJobStore() { sqlite3_close(db_); }

absl::Status SqliteJobStore::Exec(const char* sql) {
  char* error = nullptr;
  if (sqlite3_exec(db_, sql, nullptr, nullptr, &error) != SQLITE_OK) {
    const std::string message = error != nullptr ? error : "unknown error";
    sqlite3_free(error);
    return absl::InternalError(absl::StrCat("job store: ", message));
  }
  return absl::OkStatus();
}

absl::Status SqliteJobStore::Put(const JobRecord& job) {
  std::lock_guard<std::mutex> lock(mu_);
  Statement stmt(db_, "INSERT OR REPLACE INTO jobs (id, seq, record) VALUES (?, ?, ?);");
  if (!stmt.ok()) return SqlError(db_, "prepare put");
  const std::string record = ToJson(job).dump();
  sqlite3_bind_text(stmt.get(), 1, job.id.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_int64(stmt.get(), 2, job.sequence);
  sqlite3_bind_text(stmt.get(), 3, record.c_str(), -1, SQLITE_TRANSIENT);
  if (sqlite3_step(stmt.get()) != SQLITE_DONE) return SqlError(db_, "put");
  return absl::OkStatus();
}

absl::StatusOr<JobRecord> SqliteJobStore::Get(const std::string& id) {
  std::lock_guard<std::mutex> lock(mu_);
  Statement stmt(db_, "SELECT record FROM jobs WHERE id = ?;");
  if (!stmt.ok()) return SqlError(db_, "prepare get");
  sqlite3_bind_text(stmt.get(), 1, id.c_str(), -1, SQLITE_TRANSIENT);
  const int rc = sqlite3_step(stmt.get());
  if (rc == SQLITE_DONE) return absl::NotFoundError(absl::StrCat("job '", id, "' not found"));
  if (rc != SQLITE_ROW) return SqlError(db_, "get");
  return RowToJob(stmt.get());
}

absl::StatusOr<std::vector<JobRecord>> SqliteJobStore::List() {
  std::lock_guard<std::mutex> lock(mu_);
  Statement stmt(db_, "SELECT record FROM jobs ORDER BY seq;");
  if (!stmt.ok()) return SqlError(db_, "prepare list");
  std::vector<JobRecord> jobs;
  int rc;
  while ((rc = sqlite3_step(stmt.get())) == SQLITE_ROW) {
    absl::StatusOr<JobRecord> job = RowToJob(stmt.get());
    if (!job.ok()) return job.status();
    jobs.push_back(*std::move(job));
  }
  if (rc != SQLITE_DONE) return SqlError(db_, "list");
  return jobs;
}

absl::Status SqliteJobStore::Delete(const std::string& id) {
  std::lock_guard<std::mutex> lock(mu_);
  Statement stmt(db_, "DELETE FROM jobs WHERE id = ?;");
  if (!stmt.ok()) return SqlError(db_, "prepare delete");
  sqlite3_bind_text(stmt.get(), 1, id.c_str(), -1, SQLITE_TRANSIENT);
  if (sqlite3_step(stmt.get()) != SQLITE_DONE) return SqlError(db_, "delete");
  if (sqlite3_changes(db_) == 0)
    return absl::NotFoundError(absl::StrCat("job '", id, "' not found"));
  return absl::OkStatus();
}

}  // namespace xrl::server
