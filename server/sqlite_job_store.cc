#include "server/sqlite_job_store.h"

#include <spdlog/spdlog.h>
#include <sqlite3.h>

#include <cerrno>
#include <filesystem>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "server/sha256.h"

namespace xrl::server {
namespace {

// The columns every read selects, in RowToJob's order; metrics and result only in the full view.
constexpr char kColumns[] =
    "id, kind, parent, spec, state, progress, CASE WHEN ?1 THEN metrics END, "
    "CASE WHEN ?1 THEN result END, error_code, error_message, seq, create_time_ms, "
    "start_time_ms, end_time_ms, version, lease_epoch";

// Finalises a statement when it goes out of scope; binds by 1-based index.
class Statement {
 public:
  Statement(sqlite3* db, const std::string& sql) {
    rc_ = sqlite3_prepare_v2(db, sql.c_str(), -1, &stmt_, nullptr);
  }
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  bool ok() const { return rc_ == SQLITE_OK; }
  sqlite3_stmt* get() { return stmt_; }
  void Bind(int i, const std::string& s) {
    sqlite3_bind_text(stmt_, i, s.data(), static_cast<int>(s.size()), SQLITE_TRANSIENT);
  }
  void BindBlob(int i, const std::string& s) {
    sqlite3_bind_blob(stmt_, i, s.data(), static_cast<int>(s.size()), SQLITE_TRANSIENT);
  }
  void Bind(int i, int64_t v) { sqlite3_bind_int64(stmt_, i, v); }
  void Bind(int i, double v) { sqlite3_bind_double(stmt_, i, v); }
  int Step() { return sqlite3_step(stmt_); }

 private:
  sqlite3_stmt* stmt_ = nullptr;
  int rc_;
};

// True when SQLite's last error on `db` means the disk (or the process's file size limit) has no
// room: SQLITE_FULL, or an I/O error whose errno says so.
bool DiskFull(sqlite3* db, int code, int saved_errno) {
  const int primary = code & 0xff;
  // SQLite keeps the errno of some failed calls only; the caller's errno, saved right after the
  // failing call, covers a write past the file size limit (EFBIG) in a commit.
  const int error = sqlite3_system_errno(db) != 0 ? sqlite3_system_errno(db) : saved_errno;
  return primary == SQLITE_FULL ||
         (primary == SQLITE_IOERR && (error == ENOSPC || error == EFBIG || error == EDQUOT));
}

// RESOURCE_EXHAUSTED for a full disk (the README's promise: a client may retry once space is
// freed), INTERNAL for anything else.
absl::Status SqlStatus(sqlite3* db, int code, int saved_errno, const std::string& message) {
  if (DiskFull(db, code, saved_errno)) {
    return absl::ResourceExhaustedError(
        absl::StrCat(message, " (no space left for the job database; free some and retry)"));
  }
  return absl::InternalError(absl::StrCat(message, " (SQLite code ", code, ")"));
}

absl::Status SqlError(sqlite3* db, const std::string& what) {
  const int saved_errno = errno;  // first: anything below may change it
  return SqlStatus(db, sqlite3_extended_errcode(db), saved_errno,
                   absl::StrCat("job store: ", what, ": ", sqlite3_errmsg(db)));
}

// BEGIN IMMEDIATE ... COMMIT, rolled back unless Commit() succeeds.
class Transaction {
 public:
  explicit Transaction(sqlite3* db) : db_(db) {
    ok_ = sqlite3_exec(db_, "BEGIN IMMEDIATE;", nullptr, nullptr, nullptr) == SQLITE_OK;
  }
  ~Transaction() {
    if (ok_ && !committed_) sqlite3_exec(db_, "ROLLBACK;", nullptr, nullptr, nullptr);
  }
  bool ok() const { return ok_; }
  absl::Status Commit() {
    if (sqlite3_exec(db_, "COMMIT;", nullptr, nullptr, nullptr) != SQLITE_OK) {
      return SqlError(db_, "commit");
    }
    committed_ = true;
    return absl::OkStatus();
  }

 private:
  sqlite3* db_;
  bool ok_ = false;
  bool committed_ = false;
};

std::string Column(sqlite3_stmt* stmt, int i) {
  const void* data = sqlite3_column_blob(stmt, i);
  const int n = sqlite3_column_bytes(stmt, i);
  return data == nullptr ? std::string() : std::string(static_cast<const char*>(data), n);
}

template <typename Message>
absl::Status ParseColumn(sqlite3_stmt* stmt, int i, const std::string& id, Message* out) {
  if (sqlite3_column_type(stmt, i) == SQLITE_NULL) return absl::OkStatus();
  if (!out->ParseFromString(Column(stmt, i))) {
    return absl::DataLossError(absl::StrCat("job store: job ", id, ": a stored ",
                                            Message::descriptor()->name(), " is corrupt"));
  }
  return absl::OkStatus();
}

// The problem with a row's stored fields (kind, spec, state, metrics, result), or OK.
absl::Status RowProblem(sqlite3_stmt* stmt, const std::string& id, JobRecord* job) {
  // The kind's text becomes a JobKindId here, where it enters.
  const std::string kind = Column(stmt, 1);
  const std::optional<JobKindId> parsed = FindJobKind(kind);
  if (!parsed.has_value()) {
    return absl::DataLossError(
        absl::StrCat("job store: job ", id, ": unknown kind '", kind.substr(0, 64), "'"));
  }
  job->kind = *parsed;
  if (absl::Status s = ParseColumn(stmt, 3, id, &job->spec); !s.ok()) return s;
  const int state = sqlite3_column_int(stmt, 4);
  if (!v1::JobState_IsValid(state)) {
    return absl::DataLossError(absl::StrCat("job store: job ", id, ": unknown state ", state));
  }
  job->state = static_cast<v1::JobState>(state);
  if (absl::Status s = ParseColumn(stmt, 6, id, &job->metrics); !s.ok()) return s;
  return ParseColumn(stmt, 7, id, &job->result);
}

// A damaged row reads as a FAILED job with DATA_LOSS saying what is wrong (its bytes stay in
// jobs.db as found); Open has already taken such a row out of the queue (Quarantine).
absl::StatusOr<JobRecord> RowToJob(sqlite3_stmt* stmt) {
  JobRecord job;
  job.id = Column(stmt, 0);
  job.parent = Column(stmt, 2);
  const absl::Status problem = RowProblem(stmt, job.id, &job);
  job.progress = sqlite3_column_double(stmt, 5);
  job.error_code = sqlite3_column_int(stmt, 8);
  job.error = Column(stmt, 9);
  if (!problem.ok()) {
    job.spec.Clear();
    job.metrics.Clear();
    job.result.Clear();
    job.state = v1::FAILED;
    job.error_code = static_cast<int>(absl::StatusCode::kDataLoss);
    job.error = absl::StrCat(problem.message(), " (quarantined; the row is kept as found)");
  }
  job.sequence = sqlite3_column_int64(stmt, 10);
  job.create_time_ms = sqlite3_column_int64(stmt, 11);
  job.start_time_ms = sqlite3_column_int64(stmt, 12);
  job.end_time_ms = sqlite3_column_int64(stmt, 13);
  job.version = sqlite3_column_int64(stmt, 14);
  job.lease_epoch = sqlite3_column_int64(stmt, 15);
  return job;
}

// Stored bytes of a row, for the page-size cap.
size_t RowBytes(sqlite3_stmt* stmt) {
  size_t n = 0;
  for (int i = 0; i < 16; ++i) n += static_cast<size_t>(sqlite3_column_bytes(stmt, i));
  return n;
}

}  // namespace

absl::StatusOr<std::unique_ptr<SqliteJobStore>> SqliteJobStore::Open(
    const std::string& path, const LocalArtifactStore* artifacts) {
  sqlite3* db = nullptr;
  const int rc =
      sqlite3_open_v2(path.c_str(), &db,
                      SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_FULLMUTEX, nullptr);
  if (rc != SQLITE_OK) {
    const std::string message = db != nullptr ? sqlite3_errmsg(db) : "out of memory";
    sqlite3_close(db);
    return absl::InternalError(absl::StrCat("cannot open job database '", path, "': ", message));
  }
  std::unique_ptr<SqliteJobStore> store(new SqliteJobStore(db, artifacts));
  for (const char* sql : {"PRAGMA journal_mode=WAL;", "PRAGMA synchronous=FULL;"}) {
    if (absl::Status s = store->Exec(sql); !s.ok()) return s;
  }
  std::lock_guard<std::mutex> lock(store->mu_);
  if (absl::Status s = store->MigrateLocked(); !s.ok()) {
    return absl::Status(s.code(), absl::StrCat(path, ": ", s.message()));
  }
  if (absl::Status s = store->QuarantineLocked(); !s.ok()) {
    return absl::Status(s.code(), absl::StrCat(path, ": ", s.message()));
  }
  return store;
}

SqliteJobStore::~SqliteJobStore() { sqlite3_close(db_); }

absl::StatusOr<std::vector<SqliteJobStore::RowCheck>> SqliteJobStore::ScanReadOnly(
    const std::string& path) {
  // A URI, so that the file is opened read-only and, without a WAL file (after a clean stop),
  // as immutable: SQLite then creates no -wal or -shm file beside it.
  std::string uri = "file:";
  for (const char c : path) {
    if (c == '%' || c == '?' || c == '#') {
      absl::StrAppend(&uri, absl::StrFormat("%%%02X", c));
    } else {
      uri += c;
    }
  }
  uri += "?mode=ro";
  std::error_code ec;
  if (!std::filesystem::exists(path + "-wal", ec)) uri += "&immutable=1";
  sqlite3* db = nullptr;
  const int rc = sqlite3_open_v2(uri.c_str(), &db, SQLITE_OPEN_READONLY | SQLITE_OPEN_URI, nullptr);
  const std::unique_ptr<sqlite3, int (*)(sqlite3*)> owned(db, sqlite3_close);
  if (rc != SQLITE_OK) {
    return absl::InternalError(absl::StrCat("cannot open '", path, "' read-only: ",
                                            db != nullptr ? sqlite3_errmsg(db) : "out of memory"));
  }
  Statement version(db, "SELECT MAX(version) FROM schema_version;");
  if (!version.ok() || version.Step() != SQLITE_ROW) {
    return absl::InternalError(
        absl::StrCat(path, ": no schema version (", sqlite3_errmsg(db), ")"));
  }
  if (sqlite3_column_int64(version.get(), 0) != kSchemaVersion) {
    return absl::FailedPreconditionError(
        absl::StrCat(path, ": schema version ", sqlite3_column_int64(version.get(), 0),
                     "; this xrld knows version ", kSchemaVersion));
  }
  Statement scan(db, absl::StrCat("SELECT ", kColumns, " FROM jobs ORDER BY seq;"));
  if (!scan.ok()) return SqlError(db, "prepare scan");
  scan.Bind(1, int64_t{1});
  std::vector<RowCheck> rows;
  int step;
  while ((step = scan.Step()) == SQLITE_ROW) {
    RowCheck row;
    JobRecord job;
    row.id = Column(scan.get(), 0);
    row.problem = ValidateJobId(row.id);
    if (row.problem.ok()) row.problem = RowProblem(scan.get(), row.id, &job);
    row.kind = job.kind;
    row.state = job.state;
    rows.push_back(std::move(row));
  }
  if (step != SQLITE_DONE) return SqlError(db, "scan");
  return rows;
}

absl::Status SqliteJobStore::Exec(const char* sql) {
  char* error = nullptr;
  if (const int rc = sqlite3_exec(db_, sql, nullptr, nullptr, &error); rc != SQLITE_OK) {
    const int saved_errno = errno;
    const std::string message = error != nullptr ? error : "unknown error";
    sqlite3_free(error);
    return SqlStatus(db_, sqlite3_extended_errcode(db_), saved_errno,
                     absl::StrCat("job store: ", message));
  }
  return absl::OkStatus();
}

absl::Status SqliteJobStore::QuarantineLocked() {
  // Only unfinished rows can be claimed; a finished damaged row already reads as FAILED.
  Statement scan(
      db_, absl::StrCat("SELECT ", kColumns, " FROM jobs WHERE state NOT IN (",
                        static_cast<int>(v1::SUCCEEDED), ", ", static_cast<int>(v1::FAILED), ", ",
                        static_cast<int>(v1::CANCELLED), ");"));
  if (!scan.ok()) return SqlError(db_, "prepare quarantine scan");
  scan.Bind(1, int64_t{1});
  std::vector<std::pair<std::string, std::string>> damaged;  // id, problem
  int rc;
  while ((rc = scan.Step()) == SQLITE_ROW) {
    JobRecord job;
    const std::string id = Column(scan.get(), 0);
    if (absl::Status s = RowProblem(scan.get(), id, &job); !s.ok()) {
      damaged.emplace_back(id, std::string(s.message()));
    }
  }
  if (rc != SQLITE_DONE) return SqlError(db_, "quarantine scan");
  for (const auto& [id, problem] : damaged) {
    spdlog::error("{}: the job is quarantined (shown FAILED with DATA_LOSS)", problem);
    Statement update(db_,
                     "UPDATE jobs SET state = ?1, error_code = ?2, error_message = ?3, "
                     "version = version + 1 WHERE id = ?4;");
    if (!update.ok()) return SqlError(db_, "prepare quarantine");
    update.Bind(1, static_cast<int64_t>(v1::FAILED));
    update.Bind(2, static_cast<int64_t>(absl::StatusCode::kDataLoss));
    update.Bind(3, absl::StrCat(problem, " (quarantined; the row is kept as found)"));
    update.Bind(4, id);
    if (update.Step() != SQLITE_DONE) return SqlError(db_, "quarantine");
  }
  return absl::OkStatus();
}

absl::Status SqliteJobStore::MigrateLocked() {
  Transaction tx(db_);
  if (!tx.ok()) return SqlError(db_, "begin");
  // Schema 1 (xrld before the typed job contract) kept one JSON record per job and no
  // schema_version table.
  Statement old(db_, "SELECT 1 FROM pragma_table_info('jobs') WHERE name = 'record';");
  if (!old.ok()) return SqlError(db_, "prepare schema check");
  if (old.Step() == SQLITE_ROW) {
    return absl::FailedPreconditionError(
        "the job database was written by an earlier xrld (schema 1, untyped JSON records); "
        "start with a new --data-dir, or move jobs.db and artifacts/ away");
  }
  if (absl::Status s =
          Exec("CREATE TABLE IF NOT EXISTS schema_version (version INTEGER NOT NULL);");
      !s.ok()) {
    return s;
  }
  Statement version(db_, "SELECT MAX(version) FROM schema_version;");
  if (!version.ok() || version.Step() != SQLITE_ROW) return SqlError(db_, "schema version");
  const bool fresh = sqlite3_column_type(version.get(), 0) == SQLITE_NULL;
  const int64_t found = sqlite3_column_int64(version.get(), 0);
  if (!fresh && found != kSchemaVersion) {
    return absl::FailedPreconditionError(
        absl::StrCat("the job database has schema version ", found, "; this xrld knows version ",
                     kSchemaVersion, found > kSchemaVersion ? " (upgrade xrld)" : ""));
  }
  if (fresh) {
    for (const char* sql :
         {// seq is the submission order and the page token; AUTOINCREMENT never reuses one.
          "CREATE TABLE jobs (seq INTEGER PRIMARY KEY AUTOINCREMENT, id TEXT NOT NULL UNIQUE, "
          "kind TEXT NOT NULL, parent TEXT NOT NULL, spec BLOB NOT NULL, state INTEGER NOT "
          "NULL, progress REAL NOT NULL, metrics BLOB, result BLOB, error_code INTEGER NOT "
          "NULL, error_message TEXT NOT NULL, create_time_ms INTEGER NOT NULL, start_time_ms "
          "INTEGER NOT NULL, end_time_ms INTEGER NOT NULL, version INTEGER NOT NULL, "
          "lease_epoch INTEGER NOT NULL, lease_owner TEXT NOT NULL);",
          "CREATE INDEX jobs_state ON jobs(state, seq);",
          "CREATE INDEX jobs_kind ON jobs(kind, seq);",
          "CREATE INDEX jobs_parent ON jobs(parent, seq);",
          // job_id reads ref_id's artifact: ref_id cannot be deleted while job_id exists.
          "CREATE TABLE job_refs (ref_id TEXT NOT NULL, job_id TEXT NOT NULL, "
          "PRIMARY KEY (ref_id, job_id));",
          "CREATE INDEX job_refs_job ON job_refs(job_id);",
          "INSERT INTO schema_version (version) VALUES (2);"}) {
      if (absl::Status s = Exec(sql); !s.ok()) return s;
    }
  }
  // Added to schema 2 without a version change: older servers never read them.
  if (absl::Status s =
          Exec("CREATE TABLE IF NOT EXISTS checkpoints (job_id TEXT PRIMARY KEY, epoch INTEGER "
               "NOT NULL, sha256 TEXT NOT NULL, data BLOB NOT NULL);");
      !s.ok()) {
    return s;
  }
  // Environments registered at run time (EnvironmentService.AddEnv).
  if (absl::Status s =
          Exec("CREATE TABLE IF NOT EXISTS envs (id TEXT PRIMARY KEY, target TEXT NOT NULL, "
               "ppo_preset TEXT NOT NULL, description BLOB NOT NULL, create_time_ms INTEGER NOT "
               "NULL);");
      !s.ok()) {
    return s;
  }
  // A user asked to cancel the RUNNING job job_id: a restart ends it CANCELLED (RequeueRunning)
  // instead of running it again. Goes with the job's Finish and Delete.
  if (absl::Status s =
          Exec("CREATE TABLE IF NOT EXISTS cancel_requests (job_id TEXT PRIMARY KEY);");
      !s.ok()) {
    return s;
  }
  return tx.Commit();
}

absl::Status SqliteJobStore::WriteArtifact(const std::string& id,
                                           const std::optional<std::string>& artifact) {
  if (!artifact.has_value()) return absl::OkStatus();
  if (artifacts_ == nullptr) {
    return absl::InternalError(absl::StrCat("job store: nowhere to write job ", id, "'s artifact"));
  }
  return artifacts_->Write(id, *artifact);
}

absl::StatusOr<JobRecord> SqliteJobStore::Insert(JobRecord job,
                                                 const std::vector<std::string>& refs,
                                                 int max_queued,
                                                 const std::optional<std::string>& artifact) {
  std::lock_guard<std::mutex> lock(mu_);
  Transaction tx(db_);
  if (!tx.ok()) return SqlError(db_, "begin insert");
  if (job.state == v1::QUEUED && max_queued > 0) {
    Statement count(db_, absl::StrCat("SELECT COUNT(*) FROM jobs WHERE state = ", v1::QUEUED, ";"));
    if (!count.ok() || count.Step() != SQLITE_ROW) return SqlError(db_, "count queued");
    if (sqlite3_column_int64(count.get(), 0) >= max_queued) {
      return absl::ResourceExhaustedError(
          absl::StrCat("too many queued jobs (limit ", max_queued, "); wait or cancel some"));
    }
  }
  for (const std::string& ref : refs) {
    Statement check(db_, "SELECT state FROM jobs WHERE id = ?;");
    if (!check.ok()) return SqlError(db_, "prepare reference check");
    check.Bind(1, ref);
    const int rc = check.Step();
    if (rc != SQLITE_ROW) {
      return absl::FailedPreconditionError(
          absl::StrCat("job ", ref, " it refers to no longer exists"));
    }
    if (sqlite3_column_int(check.get(), 0) != v1::SUCCEEDED) {
      return absl::FailedPreconditionError(absl::StrCat(
          "job ", ref, " it refers to is ",
          JobStateName(static_cast<v1::JobState>(sqlite3_column_int(check.get(), 0)))));
    }
  }
  Statement stmt(db_,
                 "INSERT INTO jobs (id, kind, parent, spec, state, progress, metrics, result, "
                 "error_code, error_message, create_time_ms, start_time_ms, end_time_ms, "
                 "version, lease_epoch, lease_owner) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, "
                 "?, ?, 0, '') RETURNING seq;");
  if (!stmt.ok()) return SqlError(db_, "prepare insert");
  stmt.Bind(1, job.id);
  stmt.Bind(2, JobKindName(job.kind));
  stmt.Bind(3, job.parent);
  stmt.BindBlob(4, job.spec.SerializeAsString());
  stmt.Bind(5, static_cast<int64_t>(job.state));
  stmt.Bind(6, job.progress);
  stmt.BindBlob(7, job.metrics.SerializeAsString());
  stmt.BindBlob(8, job.result.SerializeAsString());
  stmt.Bind(9, static_cast<int64_t>(job.error_code));
  stmt.Bind(10, job.error);
  stmt.Bind(11, job.create_time_ms);
  stmt.Bind(12, job.start_time_ms);
  stmt.Bind(13, job.end_time_ms);
  stmt.Bind(14, job.version);
  const int rc = stmt.Step();
  if (rc == SQLITE_CONSTRAINT) {
    return absl::AlreadyExistsError(absl::StrCat("job id ", job.id, " is taken"));
  }
  if (rc != SQLITE_ROW) return SqlError(db_, "insert");
  job.sequence = sqlite3_column_int64(stmt.get(), 0);
  stmt.Step();  // finish the statement before the next one
  for (const std::string& ref : refs) {
    Statement link(db_, "INSERT OR IGNORE INTO job_refs (ref_id, job_id) VALUES (?, ?);");
    if (!link.ok()) return SqlError(db_, "prepare reference");
    link.Bind(1, ref);
    link.Bind(2, job.id);
    if (link.Step() != SQLITE_DONE) return SqlError(db_, "reference");
  }
  // The file goes first: a record that commits always has its artifact (a file left by a failed
  // commit is overwritten by the next job that draws the same fresh id, which never happens).
  if (absl::Status s = WriteArtifact(job.id, artifact); !s.ok()) return s;
  if (absl::Status s = tx.Commit(); !s.ok()) return s;
  return job;
}

absl::StatusOr<JobRecord> SqliteJobStore::GetLocked(const std::string& id, bool full) {
  Statement stmt(db_, absl::StrCat("SELECT ", kColumns, " FROM jobs WHERE id = ?2;"));
  if (!stmt.ok()) return SqlError(db_, "prepare get");
  stmt.Bind(1, static_cast<int64_t>(full));
  stmt.Bind(2, id);
  const int rc = stmt.Step();
  if (rc == SQLITE_DONE) return absl::NotFoundError(absl::StrCat("job '", id, "' not found"));
  if (rc != SQLITE_ROW) return SqlError(db_, "get");
  return RowToJob(stmt.get());
}

absl::StatusOr<JobRecord> SqliteJobStore::Get(const std::string& id, bool full) {
  std::lock_guard<std::mutex> lock(mu_);
  return GetLocked(id, full);
}

absl::StatusOr<JobPage> SqliteJobStore::List(const JobFilter& filter) {
  std::lock_guard<std::mutex> lock(mu_);
  // Only the filters in use appear in the SQL, so SQLite can walk the matching (column, seq)
  // index instead of scanning every job.
  std::string where = "seq > ?2";
  if (filter.kind.has_value()) absl::StrAppend(&where, " AND kind = ?3");
  if (filter.state != v1::JOB_STATE_UNSPECIFIED) absl::StrAppend(&where, " AND state = ?4");
  if (!filter.parent.empty()) absl::StrAppend(&where, " AND parent = ?5");
  Statement stmt(db_, absl::StrCat("SELECT ", kColumns, " FROM jobs WHERE ", where,
                                   " ORDER BY seq LIMIT ?6;"));
  if (!stmt.ok()) return SqlError(db_, "prepare list");
  stmt.Bind(1, static_cast<int64_t>(filter.full));
  stmt.Bind(2, filter.after_sequence);
  if (filter.kind.has_value()) stmt.Bind(3, JobKindName(*filter.kind));
  if (filter.state != v1::JOB_STATE_UNSPECIFIED) stmt.Bind(4, static_cast<int64_t>(filter.state));
  if (!filter.parent.empty()) stmt.Bind(5, filter.parent);
  // One row more than the page tells whether another page follows.
  stmt.Bind(6, static_cast<int64_t>(std::max(filter.limit, 1)) + 1);
  JobPage page;
  size_t bytes = 0;
  int rc;
  while ((rc = stmt.Step()) == SQLITE_ROW) {
    const bool full_page = static_cast<int>(page.jobs.size()) >= std::max(filter.limit, 1) ||
                           (!page.jobs.empty() && bytes >= filter.max_bytes);
    if (full_page) {
      page.next_after = page.jobs.back().sequence;
      break;
    }
    bytes += RowBytes(stmt.get());
    absl::StatusOr<JobRecord> job = RowToJob(stmt.get());
    if (!job.ok()) return job.status();
    page.jobs.push_back(*std::move(job));
  }
  if (rc != SQLITE_ROW && rc != SQLITE_DONE) return SqlError(db_, "list");
  return page;
}

absl::StatusOr<std::optional<JobRecord>> SqliteJobStore::ClaimNext(
    const std::vector<std::string>& kinds, const std::string& owner) {
  if (kinds.empty()) return std::optional<JobRecord>();
  std::lock_guard<std::mutex> lock(mu_);
  Transaction tx(db_);
  if (!tx.ok()) return SqlError(db_, "begin claim");
  std::vector<std::string> marks(kinds.size(), "?");
  Statement pick(db_,
                 absl::StrCat("SELECT id FROM jobs WHERE state = ", v1::QUEUED, " AND kind IN (",
                              absl::StrJoin(marks, ", "), ") ORDER BY seq LIMIT 1;"));
  if (!pick.ok()) return SqlError(db_, "prepare claim");
  for (size_t i = 0; i < kinds.size(); ++i) pick.Bind(static_cast<int>(i) + 1, kinds[i]);
  const int rc = pick.Step();
  if (rc == SQLITE_DONE) return std::optional<JobRecord>();
  if (rc != SQLITE_ROW) return SqlError(db_, "claim");
  const std::string id = Column(pick.get(), 0);
  Statement claim(db_, absl::StrCat("UPDATE jobs SET state = ", v1::RUNNING,
                                    ", start_time_ms = ?, lease_epoch = lease_epoch + 1, "
                                    "lease_owner = ?, version = version + 1 WHERE id = ?;"));
  if (!claim.ok()) return SqlError(db_, "prepare claim update");
  claim.Bind(1, NowMs());
  claim.Bind(2, owner);
  claim.Bind(3, id);
  if (claim.Step() != SQLITE_DONE) return SqlError(db_, "claim update");
  absl::StatusOr<JobRecord> job = GetLocked(id, /*full=*/true);
  if (!job.ok()) return job.status();
  if (absl::Status s = tx.Commit(); !s.ok()) return s;
  return std::optional<JobRecord>(*std::move(job));
}

absl::StatusOr<bool> SqliteJobStore::Renew(const std::string& id, int64_t epoch) {
  std::lock_guard<std::mutex> lock(mu_);
  Statement stmt(db_, absl::StrCat("SELECT EXISTS (SELECT 1 FROM cancel_requests WHERE job_id = "
                                   "jobs.id) FROM jobs WHERE id = ? AND lease_epoch = ? AND "
                                   "state = ",
                                   v1::RUNNING, ";"));
  if (!stmt.ok()) return SqlError(db_, "prepare renew");
  stmt.Bind(1, id);
  stmt.Bind(2, epoch);
  const int rc = stmt.Step();
  if (rc == SQLITE_ROW) return sqlite3_column_int(stmt.get(), 0) != 0;
  if (rc == SQLITE_DONE) {
    return absl::AbortedError(absl::StrCat("job ", id, ": run ", epoch, " lost its claim"));
  }
  return SqlError(db_, "renew");
}

absl::Status SqliteJobStore::SaveProgress(const JobRecord& job, int64_t epoch) {
  std::lock_guard<std::mutex> lock(mu_);
  Statement stmt(db_, absl::StrCat("UPDATE jobs SET progress = ?, metrics = ?, version = ? WHERE "
                                   "id = ? AND lease_epoch = ? AND state = ",
                                   v1::RUNNING, ";"));
  if (!stmt.ok()) return SqlError(db_, "prepare progress");
  stmt.Bind(1, job.progress);
  stmt.BindBlob(2, job.metrics.SerializeAsString());
  stmt.Bind(3, job.version);
  stmt.Bind(4, job.id);
  stmt.Bind(5, epoch);
  if (stmt.Step() != SQLITE_DONE) return SqlError(db_, "progress");
  if (sqlite3_changes(db_) == 0) {
    return absl::AbortedError(absl::StrCat("job ", job.id, ": run ", epoch, " lost its claim"));
  }
  return absl::OkStatus();
}

absl::Status SqliteJobStore::Finish(const JobRecord& job, int64_t epoch,
                                    const std::optional<std::string>& artifact) {
  std::lock_guard<std::mutex> lock(mu_);
  Transaction tx(db_);
  if (!tx.ok()) return SqlError(db_, "begin finish");
  Statement stmt(db_, absl::StrCat("UPDATE jobs SET state = ?, progress = ?, metrics = ?, "
                                   "result = ?, error_code = ?, error_message = ?, end_time_ms = "
                                   "?, version = ?, lease_owner = '' WHERE id = ? AND "
                                   "lease_epoch = ? AND state = ",
                                   v1::RUNNING, ";"));
  if (!stmt.ok()) return SqlError(db_, "prepare finish");
  stmt.Bind(1, static_cast<int64_t>(job.state));
  stmt.Bind(2, job.progress);
  stmt.BindBlob(3, job.metrics.SerializeAsString());
  stmt.BindBlob(4, job.result.SerializeAsString());
  stmt.Bind(5, static_cast<int64_t>(job.error_code));
  stmt.Bind(6, job.error);
  stmt.Bind(7, job.end_time_ms);
  stmt.Bind(8, job.version);
  stmt.Bind(9, job.id);
  stmt.Bind(10, epoch);
  if (stmt.Step() != SQLITE_DONE) return SqlError(db_, "finish");
  if (sqlite3_changes(db_) == 0) {
    return absl::AbortedError(absl::StrCat("job ", job.id, ": run ", epoch, " lost its claim"));
  }
  if (absl::Status s = DeleteCheckpointLocked(job.id); !s.ok()) return s;
  if (absl::Status s = DeleteCancelRequestLocked(job.id); !s.ok()) return s;
  // Inside the transaction, after the fencing check: a run that lost its claim writes no file,
  // and the record commits only once its artifact is durable.
  if (absl::Status s = WriteArtifact(job.id, artifact); !s.ok()) return s;
  return tx.Commit();
}

absl::Status SqliteJobStore::DeleteCheckpointLocked(const std::string& id) {
  Statement stmt(db_, "DELETE FROM checkpoints WHERE job_id = ?;");
  if (!stmt.ok()) return SqlError(db_, "prepare checkpoint removal");
  stmt.Bind(1, id);
  if (stmt.Step() != SQLITE_DONE) return SqlError(db_, "checkpoint removal");
  return absl::OkStatus();
}

absl::Status SqliteJobStore::DeleteCancelRequestLocked(const std::string& id) {
  Statement stmt(db_, "DELETE FROM cancel_requests WHERE job_id = ?;");
  if (!stmt.ok()) return SqlError(db_, "prepare cancel request removal");
  stmt.Bind(1, id);
  if (stmt.Step() != SQLITE_DONE) return SqlError(db_, "cancel request removal");
  return absl::OkStatus();
}

absl::Status SqliteJobStore::SaveCheckpoint(const std::string& id, int64_t epoch,
                                            const std::string& bytes) {
  std::lock_guard<std::mutex> lock(mu_);
  Statement stmt(db_, absl::StrCat("INSERT OR REPLACE INTO checkpoints (job_id, epoch, sha256, "
                                   "data) SELECT id, lease_epoch, ?, ? FROM jobs WHERE id = ? AND "
                                   "lease_epoch = ? AND state = ",
                                   v1::RUNNING, ";"));
  if (!stmt.ok()) return SqlError(db_, "prepare checkpoint");
  stmt.Bind(1, Sha256Hex(bytes));
  stmt.BindBlob(2, bytes);
  stmt.Bind(3, id);
  stmt.Bind(4, epoch);
  if (stmt.Step() != SQLITE_DONE) return SqlError(db_, "checkpoint");
  if (sqlite3_changes(db_) == 0) {
    return absl::AbortedError(absl::StrCat("job ", id, ": run ", epoch, " lost its claim"));
  }
  return absl::OkStatus();
}

absl::StatusOr<std::optional<std::string>> SqliteJobStore::LoadCheckpoint(const std::string& id) {
  std::lock_guard<std::mutex> lock(mu_);
  Statement stmt(db_, "SELECT sha256, data FROM checkpoints WHERE job_id = ?;");
  if (!stmt.ok()) return SqlError(db_, "prepare checkpoint read");
  stmt.Bind(1, id);
  const int rc = stmt.Step();
  if (rc == SQLITE_DONE) return std::optional<std::string>();
  if (rc != SQLITE_ROW) return SqlError(db_, "checkpoint read");
  std::string data = Column(stmt.get(), 1);
  if (Sha256Hex(data) != Column(stmt.get(), 0)) {
    return absl::DataLossError(absl::StrCat("checkpoint of job '", id,
                                            "' is damaged: its bytes no longer match their "
                                            "SHA-256"));
  }
  return std::optional<std::string>(std::move(data));
}

absl::StatusOr<JobRecord> SqliteJobStore::Cancel(const std::string& id) {
  std::lock_guard<std::mutex> lock(mu_);
  Transaction tx(db_);
  if (!tx.ok()) return SqlError(db_, "begin cancel");
  Statement stmt(db_, absl::StrCat("UPDATE jobs SET state = ", v1::CANCELLED,
                                   ", error_code = 1, error_message = 'cancelled before it "
                                   "started', end_time_ms = ?, version = version + 1 WHERE id = ? "
                                   "AND state = ",
                                   v1::QUEUED, ";"));
  if (!stmt.ok()) return SqlError(db_, "prepare cancel");
  stmt.Bind(1, NowMs());
  stmt.Bind(2, id);
  if (stmt.Step() != SQLITE_DONE) return SqlError(db_, "cancel");
  // A running job keeps running until its run sees the token, but the request is durable: if the
  // server dies first, RequeueRunning ends the job CANCELLED instead of running it again.
  Statement mark(db_, absl::StrCat("INSERT OR IGNORE INTO cancel_requests (job_id) SELECT id FROM "
                                   "jobs WHERE id = ? AND state = ",
                                   v1::RUNNING, ";"));
  if (!mark.ok()) return SqlError(db_, "prepare cancel request");
  mark.Bind(1, id);
  if (mark.Step() != SQLITE_DONE) return SqlError(db_, "cancel request");
  absl::StatusOr<JobRecord> job = GetLocked(id, /*full=*/true);
  if (!job.ok()) return job.status();
  if (absl::Status s = tx.Commit(); !s.ok()) return s;
  return job;
}

absl::StatusOr<int> SqliteJobStore::RequeueRunning() {
  std::lock_guard<std::mutex> lock(mu_);
  Transaction tx(db_);
  if (!tx.ok()) return SqlError(db_, "begin requeue");
  // Runs a user asked to cancel end now, as their run would have ended them; the rest go back to
  // the queue.
  const std::string requested =
      absl::StrCat("state = ", v1::RUNNING, " AND id IN (SELECT job_id FROM cancel_requests)");
  Statement drop(db_, absl::StrCat("DELETE FROM checkpoints WHERE job_id IN (SELECT id FROM jobs "
                                   "WHERE ",
                                   requested, ");"));
  if (!drop.ok()) return SqlError(db_, "prepare requeue");
  if (drop.Step() != SQLITE_DONE) return SqlError(db_, "requeue");
  Statement end(db_, absl::StrCat("UPDATE jobs SET state = ", v1::CANCELLED,
                                  ", error_code = ", static_cast<int>(absl::StatusCode::kCancelled),
                                  ", error_message = 'cancelled while running (the server "
                                  "stopped before the run did; ended at the restart)', "
                                  "end_time_ms = ?, lease_owner = '', version = version + 1 "
                                  "WHERE ",
                                  requested, ";"));
  if (!end.ok()) return SqlError(db_, "prepare requeue");
  end.Bind(1, NowMs());
  if (end.Step() != SQLITE_DONE) return SqlError(db_, "requeue");
  if (const int cancelled = sqlite3_changes(db_); cancelled > 0) {
    spdlog::info("{} interrupted job(s) asked to cancel before the restart ended CANCELLED",
                 cancelled);
  }
  if (absl::Status s = Exec("DELETE FROM cancel_requests;"); !s.ok()) return s;
  Statement stmt(db_, absl::StrCat("UPDATE jobs SET state = ", v1::QUEUED,
                                   ", progress = 0, metrics = NULL, start_time_ms = 0, "
                                   "lease_owner = '', version = version + 1 WHERE state = ",
                                   v1::RUNNING, ";"));
  if (!stmt.ok()) return SqlError(db_, "prepare requeue");
  if (stmt.Step() != SQLITE_DONE) return SqlError(db_, "requeue");
  const int requeued = sqlite3_changes(db_);
  if (absl::Status s = tx.Commit(); !s.ok()) return s;
  return requeued;
}

absl::Status SqliteJobStore::Delete(const std::string& id) {
  std::lock_guard<std::mutex> lock(mu_);
  Transaction tx(db_);
  if (!tx.ok()) return SqlError(db_, "begin delete");
  absl::StatusOr<JobRecord> job = GetLocked(id, /*full=*/false);
  if (!job.ok()) return job.status();
  if (!job->done()) {
    return absl::FailedPreconditionError(
        absl::StrCat("job '", id, "' is ", JobStateName(job->state), "; cancel it first"));
  }
  // A pipeline reads its children's results until it ends: a child goes only after its parent.
  if (!job->parent.empty()) {
    absl::StatusOr<JobRecord> parent = GetLocked(job->parent, /*full=*/false);
    if (parent.ok() && !parent->done()) {
      return absl::FailedPreconditionError(
          absl::StrCat("job '", id, "' is a child of pipeline ", parent->id, ", which is ",
                       JobStateName(parent->state),
                       " and still reads it; delete it once the pipeline has ended"));
    }
    if (!parent.ok() && parent.status().code() != absl::StatusCode::kNotFound) {
      return parent.status();
    }
  }
  Statement users(db_, "SELECT job_id FROM job_refs WHERE ref_id = ? LIMIT 1;");
  if (!users.ok()) return SqlError(db_, "prepare reference check");
  users.Bind(1, id);
  if (users.Step() == SQLITE_ROW) {
    return absl::FailedPreconditionError(absl::StrCat(
        "job '", id, "' is used by job ", Column(users.get(), 0), "; delete that one first"));
  }
  for (const char* sql :
       {"DELETE FROM jobs WHERE id = ?;", "DELETE FROM job_refs WHERE job_id = ?;",
        "DELETE FROM checkpoints WHERE job_id = ?;",
        "DELETE FROM cancel_requests WHERE job_id = ?;"}) {
    Statement stmt(db_, sql);
    if (!stmt.ok()) return SqlError(db_, "prepare delete");
    stmt.Bind(1, id);
    if (stmt.Step() != SQLITE_DONE) return SqlError(db_, "delete");
  }
  // Invariant: the artifact goes before the record is committed gone, so a failed removal
  // leaves both in place.
  if (artifacts_ != nullptr) {
    if (absl::Status s = artifacts_->Remove(id); !s.ok()) return s;
  }
  return tx.Commit();
}

absl::Status SqliteJobStore::PutEnv(const StoredEnv& env) {
  std::lock_guard<std::mutex> lock(mu_);
  Statement stmt(db_,
                 "INSERT OR REPLACE INTO envs (id, target, ppo_preset, description, "
                 "create_time_ms) VALUES (?, ?, ?, ?, ?);");
  if (!stmt.ok()) return SqlError(db_, "prepare environment insert");
  stmt.Bind(1, env.id);
  stmt.Bind(2, env.target);
  stmt.Bind(3, env.ppo_preset);
  stmt.BindBlob(4, env.description);
  stmt.Bind(5, env.create_time_ms);
  if (stmt.Step() != SQLITE_DONE) return SqlError(db_, "environment insert");
  return absl::OkStatus();
}

absl::Status SqliteJobStore::DeleteEnv(const std::string& id) {
  std::lock_guard<std::mutex> lock(mu_);
  Statement stmt(db_, "DELETE FROM envs WHERE id = ?;");
  if (!stmt.ok()) return SqlError(db_, "prepare environment delete");
  stmt.Bind(1, id);
  if (stmt.Step() != SQLITE_DONE) return SqlError(db_, "environment delete");
  if (sqlite3_changes(db_) == 0) {
    return absl::NotFoundError(absl::StrCat("no registered environment '", id, "'"));
  }
  return absl::OkStatus();
}

absl::StatusOr<std::vector<StoredEnv>> SqliteJobStore::ListEnvs() {
  std::lock_guard<std::mutex> lock(mu_);
  Statement stmt(db_,
                 "SELECT id, target, ppo_preset, description, create_time_ms FROM envs ORDER BY "
                 "id;");
  if (!stmt.ok()) return SqlError(db_, "prepare environment list");
  std::vector<StoredEnv> out;
  int rc = 0;
  while ((rc = stmt.Step()) == SQLITE_ROW) {
    out.push_back({Column(stmt.get(), 0), Column(stmt.get(), 1), Column(stmt.get(), 2),
                   Column(stmt.get(), 3), sqlite3_column_int64(stmt.get(), 4)});
  }
  if (rc != SQLITE_DONE) return SqlError(db_, "environment list");
  return out;
}

}  // namespace xrl::server
