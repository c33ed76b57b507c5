#include "server/pg_job_store.h"

#include <libpq-fe.h>
#include <poll.h>

#include <algorithm>
#include <limits>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "spdlog/spdlog.h"

namespace xrl::server {
namespace {

constexpr int64_t kAdvisoryLockKey = 0x78726c6a6f6273;  // "xrljobs": serialises migrations

// The columns every job read selects, in RowToJob's order; metrics and result only when $1.
constexpr char kColumns[] =
    "id, kind, parent, spec, state, progress, CASE WHEN $1::boolean THEN metrics END, "
    "CASE WHEN $1::boolean THEN result END, error_code, error_message, seq, create_time_ms, "
    "start_time_ms, end_time_ms, version, lease_epoch";
constexpr char kAllColumns[] =
    "id, kind, parent, spec, state, progress, metrics, result, error_code, error_message, seq, "
    "create_time_ms, start_time_ms, end_time_ms, version, lease_epoch";

std::string S(v1::JobState state) { return std::to_string(static_cast<int>(state)); }

// Why a run marked for cancellation ended without its run ending it.
constexpr char kCancelledAtRestart[] =
    "cancelled while running (its server stopped before the run did; ended by the store)";

// The SET terms that end a RUNNING job marked for cancellation (cancel_requested) at time
// $<now_param>, and clear the run's progress for one going back to the queue; the state term is
// the caller's.
std::string EndIfCancelRequested(int now_param) {
  return absl::StrCat(
      "progress = CASE WHEN cancel_requested THEN progress ELSE 0 END, metrics = CASE WHEN "
      "cancel_requested THEN metrics END, start_time_ms = CASE WHEN cancel_requested THEN "
      "start_time_ms ELSE 0 END, end_time_ms = CASE WHEN cancel_requested THEN $",
      now_param, "::bigint ELSE end_time_ms END, error_code = CASE WHEN cancel_requested THEN ",
      static_cast<int>(absl::StatusCode::kCancelled),
      " ELSE error_code END, error_message = CASE WHEN cancel_requested THEN '",
      kCancelledAtRestart, "' ELSE error_message END");
}

// A double as text that parses back to the same value.
PgParam Real(double v) { return PgParam::Text(absl::StrFormat("%.17g", v)); }

absl::Status WithContext(const absl::Status& s, const std::string& what) {
  return absl::Status(s.code(), absl::StrCat("job store: ", what, ": ", s.message()));
}

int HexDigit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

// A bytea column in PostgreSQL's text output ("\x" then hex digits).
absl::StatusOr<std::string> DecodeBytea(const std::string& text) {
  if (text.size() < 2 || text[0] != '\\' || text[1] != 'x' || text.size() % 2 != 0) {
    return absl::DataLossError("a stored bytea value is not in hex format");
  }
  std::string out;
  out.reserve(text.size() / 2 - 1);
  for (size_t i = 2; i < text.size(); i += 2) {
    const int hi = HexDigit(text[i]);
    const int lo = HexDigit(text[i + 1]);
    if (hi < 0 || lo < 0) return absl::DataLossError("a stored bytea value is not hex");
    out.push_back(static_cast<char>(hi * 16 + lo));
  }
  return out;
}

template <typename Message>
absl::Status ParseColumn(const PgResult& r, int row, int col, const std::string& id, Message* out) {
  if (r.is_null(row, col)) return absl::OkStatus();
  absl::StatusOr<std::string> bytes = DecodeBytea(r.text(row, col));
  if (!bytes.ok() || !out->ParseFromString(*bytes)) {
    return absl::DataLossError(absl::StrCat("job store: job ", id, ": a stored ",
                                            Message::descriptor()->name(), " is corrupt"));
  }
  return absl::OkStatus();
}

absl::StatusOr<JobRecord> RowToJob(const PgResult& r, int row) {
  JobRecord job;
  job.id = r.text(row, 0);
  // The kind's text becomes a JobKindId here, where it enters.
  const std::string kind = r.text(row, 1);
  const std::optional<JobKindId> parsed = FindJobKind(kind);
  if (!parsed.has_value()) {
    return absl::DataLossError(
        absl::StrCat("job store: job ", job.id, ": unknown kind '", kind.substr(0, 64), "'"));
  }
  job.kind = *parsed;
  job.parent = r.text(row, 2);
  if (absl::Status s = ParseColumn(r, row, 3, job.id, &job.spec); !s.ok()) return s;
  const int64_t state = r.int64(row, 4);
  if (!v1::JobState_IsValid(static_cast<int>(state))) {
    return absl::DataLossError(absl::StrCat("job store: job ", job.id, ": unknown state ", state));
  }
  job.state = static_cast<v1::JobState>(state);
  job.progress = r.real(row, 5);
  if (absl::Status s = ParseColumn(r, row, 6, job.id, &job.metrics); !s.ok()) return s;
  if (absl::Status s = ParseColumn(r, row, 7, job.id, &job.result); !s.ok()) return s;
  job.error_code = static_cast<int>(r.int64(row, 8));
  job.error = r.text(row, 9);
  job.sequence = r.int64(row, 10);
  job.create_time_ms = r.int64(row, 11);
  job.start_time_ms = r.int64(row, 12);
  job.end_time_ms = r.int64(row, 13);
  job.version = r.int64(row, 14);
  job.lease_epoch = r.int64(row, 15);
  return job;
}

size_t RowBytes(const PgResult& r, int row) {
  size_t n = 0;
  for (int col = 0; col < 16; ++col) n += r.text(row, col).size() / 2;
  return n;
}

absl::Status LostClaim(const std::string& id, int64_t epoch) {
  return absl::AbortedError(absl::StrCat("job ", id, ": run ", epoch, " lost its claim"));
}

// BEGIN ... COMMIT on one connection, rolled back unless Commit() succeeds.
class Transaction {
 public:
  explicit Transaction(PgConnection& conn) : conn_(conn) { begun_ = conn_.Run("BEGIN"); }
  ~Transaction() {
    if (begun_.ok() && !done_) (void)conn_.Run("ROLLBACK");
  }
  const absl::Status& begun() const { return begun_; }
  absl::Status Commit() {
    done_ = true;
    return conn_.Run("COMMIT");
  }

 private:
  PgConnection& conn_;
  absl::Status begun_;
  bool done_ = false;
};

// Reads artifacts from the jobs' `artifact` column and the artifacts table.
class PgArtifactStore final : public ArtifactStore {
 public:
  explicit PgArtifactStore(PgPool* pool) : pool_(pool) {}

  absl::StatusOr<std::string> ReadBytes(const std::string& job_id) const override {
    return ReadRange(job_id, 0, std::numeric_limits<int32_t>::max());
  }
  absl::StatusOr<int64_t> Size(const std::string& job_id) const override {
    absl::StatusOr<PgPool::Lease> conn = pool_->Acquire();
    if (!conn.ok()) return conn.status();
    absl::StatusOr<PgResult> r = (*conn)->Exec(
        "SELECT a.size FROM jobs j JOIN artifacts a ON a.sha256 = j.artifact WHERE j.id = $1",
        {PgParam::Text(job_id)});
    if (!r.ok()) return WithContext(r.status(), "artifact size");
    if (r->rows() == 0) return Missing(job_id);
    return r->int64(0, 0);
  }
  absl::StatusOr<std::string> ReadRange(const std::string& job_id, int64_t offset,
                                        int64_t max_bytes) const override {
    absl::StatusOr<PgPool::Lease> conn = pool_->Acquire();
    if (!conn.ok()) return conn.status();
    const int64_t length = std::clamp<int64_t>(max_bytes, 0, std::numeric_limits<int32_t>::max());
    // Artifacts are keyed by their SHA-256; a read from offset 0 (every ReadBytes, the first
    // piece of every download) checks that the bytes still hash to their key.
    absl::StatusOr<PgResult> r = (*conn)->Exec(
        "SELECT substring(a.data FROM $2::int FOR $3::int), $2::int > 1 OR sha256(a.data) = "
        "a.sha256 FROM jobs j JOIN artifacts a ON a.sha256 = j.artifact WHERE j.id = $1",
        {PgParam::Text(job_id), PgParam::Int(offset + 1), PgParam::Int(length)},
        /*binary_results=*/true);
    if (!r.ok()) return WithContext(r.status(), "artifact read");
    if (r->rows() == 0) return Missing(job_id);
    if (r->text(0, 1) != std::string(1, '\x01')) {
      return absl::DataLossError(absl::StrCat("artifact of job '", job_id,
                                              "' is damaged: its bytes no longer match their "
                                              "SHA-256 in the database"));
    }
    return r->text(0, 0);
  }

 private:
  static absl::Status Missing(const std::string& job_id) {
    return absl::NotFoundError(absl::StrCat("job '", job_id, "' has no artifact"));
  }
  PgPool* const pool_;
};

// Queues a notification in the current transaction (delivered when it commits).
absl::Status Notify(PgConnection& conn, const std::string& event, const std::string& id) {
  absl::StatusOr<PgResult> r =
      conn.Exec(absl::StrCat("SELECT pg_notify('", PgJobStore::kChannel, "', $1)"),
                {PgParam::Text(absl::StrCat(event, ":", id))});
  return r.status();
}

}  // namespace

absl::Status PgStoreOptions::Validate() const {
  if (target.uri.empty()) return absl::InvalidArgumentError("--store: a postgresql:// URI");
  if (lease_ttl.count() < 100 || lease_ttl.count() > 3600000) {
    return absl::InvalidArgumentError(absl::StrCat("lease TTL = ", lease_ttl.count(),
                                                   " ms is out of range: allowed 100..3600000"));
  }
  if (retry_backoff.count() < 0 || retry_backoff.count() > 3600000) {
    return absl::InvalidArgumentError("retry back-off is out of range: allowed 0..3600000 ms");
  }
  if (pool_size < 1 || pool_size > 64) {
    return absl::InvalidArgumentError(
        absl::StrCat("pool size = ", pool_size, " is out of range: allowed 1..64"));
  }
  return absl::OkStatus();
}

PgJobStore::PgJobStore(PgStoreOptions options)
    : options_(std::move(options)),
      pool_(options_.target, options_.pool_size),
      artifacts_(std::make_unique<PgArtifactStore>(&pool_)) {}

absl::StatusOr<std::unique_ptr<PgJobStore>> PgJobStore::Open(PgStoreOptions options) {
  if (absl::Status s = options.Validate(); !s.ok()) return s;
  std::unique_ptr<PgJobStore> store(new PgJobStore(std::move(options)));
  if (absl::Status s = store->Migrate(); !s.ok()) return s;
  // Listening before Open returns: no change made after it goes unheard.
  absl::StatusOr<std::unique_ptr<PgConnection>> listener = store->Listen();
  if (!listener.ok()) return listener.status();
  store->listen_thread_ = std::thread(
      [raw = store.get(), conn = std::shared_ptr<PgConnection>(std::move(*listener))]() mutable {
        raw->ListenLoop(std::move(conn));
      });
  return store;
}

absl::StatusOr<DataDirReport> PgJobStore::CheckReadOnly(const PgTarget& target) {
  absl::StatusOr<std::unique_ptr<PgConnection>> opened = PgConnection::Open(target);
  if (!opened.ok()) return opened.status();
  PgConnection& conn = **opened;
  // One snapshot of everything, and the server refuses any write inside it.
  if (absl::Status s = conn.Run("BEGIN TRANSACTION ISOLATION LEVEL REPEATABLE READ READ ONLY");
      !s.ok()) {
    return s;
  }
  DataDirReport report;
  absl::StatusOr<PgResult> version = conn.Exec("SELECT max(version) FROM schema_version");
  if (!version.ok() || version->rows() != 1 || version->is_null(0, 0) ||
      version->int64(0, 0) != kSchemaVersion) {
    report.problems.push_back(
        absl::StrCat(target.Redacted(), ": not a job store of schema version ", kSchemaVersion,
                     version.ok() ? "" : absl::StrCat(" (", version.status().message(), ")")));
    conn.Run("ROLLBACK").IgnoreError();
    return report;
  }
  // Per job: its row, whether it names an artifact, and whether that artifact's bytes still hash
  // to its key.
  absl::StatusOr<PgResult> rows = conn.Exec(
      absl::StrCat("SELECT ", kColumns,
                   ", j.artifact IS NOT NULL, a.sha256 = sha256(a.data) FROM jobs j LEFT JOIN "
                   "artifacts a ON a.sha256 = j.artifact ORDER BY j.seq"),
      {PgParam::Text("true")});
  if (!rows.ok()) return rows.status();
  for (int row = 0; row < rows->rows(); ++row) {
    ++report.jobs;
    const std::string id = rows->text(row, 0);
    absl::StatusOr<JobRecord> job = RowToJob(*rows, row);
    if (!job.ok()) {
      report.problems.push_back(
          absl::StrCat("job ", id, ": damaged row: ", job.status().message()));
      continue;
    }
    if (job->state != v1::SUCCEEDED || !KindStoresArtifact(job->kind)) continue;
    const std::string what =
        absl::StrCat("job ", id, " (", JobKindName(job->kind), ", SUCCEEDED): ");
    if (rows->text(row, 16) != "t") {
      report.problems.push_back(absl::StrCat(what, "its artifact is missing"));
      continue;
    }
    ++report.artifacts;
    if (rows->text(row, 17) != "t") {
      report.problems.push_back(
          absl::StrCat(what, "its artifact is damaged: its bytes do not match their SHA-256 key"));
    }
  }
  // Permissions: the job store's tables hold every user's models and datasets, so no role but
  // their owner's (and those it was granted to by name) may read or write them: PUBLIC gets none.
  absl::StatusOr<PgResult> grants = conn.Exec(
      "SELECT table_name, string_agg(privilege_type, ', ' ORDER BY privilege_type) FROM "
      "information_schema.role_table_grants WHERE grantee = 'PUBLIC' AND table_schema = "
      "current_schema() AND table_name IN ('jobs', 'job_refs', 'artifacts', 'checkpoints', "
      "'schema_version') GROUP BY table_name ORDER BY table_name");
  if (!grants.ok()) return grants.status();
  for (int row = 0; row < grants->rows(); ++row) {
    report.problems.push_back(absl::StrCat("table ", grants->text(row, 0), ": PUBLIC may ",
                                           grants->text(row, 1), " (REVOKE ALL ON ",
                                           grants->text(row, 0), " FROM PUBLIC)"));
  }
  absl::StatusOr<PgResult> orphans = conn.Exec(
      "SELECT encode(a.sha256, 'hex') FROM artifacts a WHERE NOT EXISTS (SELECT 1 FROM jobs j "
      "WHERE j.artifact = a.sha256) ORDER BY 1");
  if (!orphans.ok()) return orphans.status();
  for (int row = 0; row < orphans->rows(); ++row) {
    report.problems.push_back(
        absl::StrCat("artifact ", orphans->text(row, 0), ": orphan: no job refers to it"));
  }
  conn.Run("ROLLBACK").IgnoreError();
  return report;
}

PgJobStore::~PgJobStore() {
  stop_ = true;
  if (listen_thread_.joinable()) listen_thread_.join();
}

absl::Status PgJobStore::Migrate() {
  absl::StatusOr<PgPool::Lease> conn = pool_.Acquire();
  if (!conn.ok()) return conn.status();
  Transaction tx(**conn);
  if (!tx.begun().ok()) return tx.begun();
  for (const std::string& sql :
       {absl::StrCat("SELECT pg_advisory_xact_lock(", kAdvisoryLockKey, ")"),
        std::string("CREATE TABLE IF NOT EXISTS schema_version (version integer NOT NULL)"),
        // Added to the schema without a version change: older replicas never read it.
        std::string("CREATE TABLE IF NOT EXISTS checkpoints (job_id text PRIMARY KEY, epoch "
                    "bigint NOT NULL, sha256 bytea NOT NULL, data bytea NOT NULL)"),
        // Environments registered at run time (EnvironmentService.AddEnv), also added without
        // a version change.
        std::string("CREATE TABLE IF NOT EXISTS envs (id text PRIMARY KEY, target text NOT "
                    "NULL, ppo_preset text NOT NULL, description bytea NOT NULL, "
                    "create_time_ms bigint NOT NULL)")}) {
    if (absl::Status s = (*conn)->Run(sql); !s.ok()) return WithContext(s, "schema");
  }
  absl::StatusOr<PgResult> version = (*conn)->Exec("SELECT max(version) FROM schema_version");
  if (!version.ok()) return WithContext(version.status(), "schema version");
  if (!version->is_null(0, 0)) {
    const int64_t found = version->int64(0, 0);
    if (found != kSchemaVersion) {
      return absl::FailedPreconditionError(
          absl::StrCat("the job database has schema version ", found, "; this xrld knows version ",
                       kSchemaVersion, found > kSchemaVersion ? " (upgrade xrld)" : ""));
    }
    return tx.Commit();
  }
  const std::string running = S(v1::RUNNING);
  for (const std::string& sql :
       {// Content-addressed: one row per distinct artifact, shared by jobs that made the same.
        std::string("CREATE TABLE artifacts (sha256 bytea PRIMARY KEY, size bigint NOT NULL, "
                    "data bytea NOT NULL)"),
        // seq is the submission order and the page token. Times in *_ms are the replicas'
        // clocks (for display); lease times are the database's.
        std::string(
            "CREATE TABLE jobs (seq bigint GENERATED ALWAYS AS IDENTITY PRIMARY KEY, "
            "id text NOT NULL UNIQUE, kind text NOT NULL, parent text NOT NULL, "
            "spec bytea NOT NULL, state integer NOT NULL, progress double precision NOT NULL, "
            "metrics bytea, result bytea, error_code integer NOT NULL, "
            "error_message text NOT NULL, create_time_ms bigint NOT NULL, "
            "start_time_ms bigint NOT NULL, end_time_ms bigint NOT NULL, "
            "version bigint NOT NULL, lease_epoch bigint NOT NULL DEFAULT 0, "
            "lease_owner text NOT NULL DEFAULT '', lease_expires_at timestamptz, "
            "attempt integer NOT NULL DEFAULT 0, run_after timestamptz, "
            "cancel_requested boolean NOT NULL DEFAULT false, "
            "artifact bytea REFERENCES artifacts(sha256))"),
        std::string("CREATE INDEX jobs_state ON jobs(state, seq)"),
        std::string("CREATE INDEX jobs_kind ON jobs(kind, seq)"),
        std::string("CREATE INDEX jobs_parent ON jobs(parent, seq)"),
        std::string("CREATE INDEX jobs_artifact ON jobs(artifact)"),
        absl::StrCat("CREATE INDEX jobs_leases ON jobs(lease_expires_at) WHERE state = ", running),
        // job_id reads ref_id's artifact: ref_id cannot be deleted while job_id exists.
        std::string("CREATE TABLE job_refs (ref_id text NOT NULL, job_id text NOT NULL, "
                    "PRIMARY KEY (ref_id, job_id))"),
        std::string("CREATE INDEX job_refs_job ON job_refs(job_id)"),
        absl::StrCat("INSERT INTO schema_version (version) VALUES (", kSchemaVersion, ")")}) {
    if (absl::Status s = (*conn)->Run(sql); !s.ok()) return WithContext(s, "creating the schema");
  }
  return tx.Commit();
}

absl::StatusOr<JobRecord> PgJobStore::Insert(JobRecord job, const std::vector<std::string>& refs,
                                             int max_queued,
                                             const std::optional<std::string>& artifact) {
  absl::StatusOr<PgPool::Lease> conn = pool_.Acquire();
  if (!conn.ok()) return conn.status();
  Transaction tx(**conn);
  if (!tx.begun().ok()) return tx.begun();
  if (job.state == v1::QUEUED && max_queued > 0) {
    absl::StatusOr<PgResult> count =
        (*conn)->Exec(absl::StrCat("SELECT count(*) FROM jobs WHERE state = ", S(v1::QUEUED)));
    if (!count.ok()) return WithContext(count.status(), "count queued");
    if (count->int64(0, 0) >= max_queued) {
      return absl::ResourceExhaustedError(
          absl::StrCat("too many queued jobs (limit ", max_queued, "); wait or cancel some"));
    }
  }
  for (const std::string& ref : refs) {
    // FOR SHARE: a concurrent Delete of the reference waits for this transaction, and then sees
    // the new job_refs row.
    absl::StatusOr<PgResult> check =
        (*conn)->Exec("SELECT state FROM jobs WHERE id = $1 FOR SHARE", {PgParam::Text(ref)});
    if (!check.ok()) return WithContext(check.status(), "reference check");
    if (check->rows() == 0) {
      return absl::FailedPreconditionError(
          absl::StrCat("job ", ref, " it refers to no longer exists"));
    }
    const auto state = static_cast<v1::JobState>(check->int64(0, 0));
    if (state != v1::SUCCEEDED) {
      return absl::FailedPreconditionError(
          absl::StrCat("job ", ref, " it refers to is ", JobStateName(state)));
    }
  }
  PgParam artifact_param = PgParam::Null();
  if (artifact.has_value()) {
    artifact_param = PgParam::Binary(*artifact);
    absl::StatusOr<PgResult> a = (*conn)->Exec(
        "INSERT INTO artifacts (sha256, size, data) VALUES (sha256($1::bytea), "
        "length($1::bytea), $1::bytea) ON CONFLICT (sha256) DO NOTHING",
        {artifact_param});
    if (!a.ok()) return WithContext(a.status(), "artifact");
  }
  absl::StatusOr<PgResult> inserted = (*conn)->Exec(
      "INSERT INTO jobs (id, kind, parent, spec, state, progress, metrics, result, error_code, "
      "error_message, create_time_ms, start_time_ms, end_time_ms, version, artifact) VALUES ($1, "
      "$2, $3, $4::bytea, $5::int, $6::double precision, $7::bytea, $8::bytea, $9::int, $10, "
      "$11::bigint, $12::bigint, $13::bigint, $14::bigint, sha256($15::bytea)) ON CONFLICT (id) "
      "DO NOTHING RETURNING seq",
      {PgParam::Text(job.id), PgParam::Text(JobKindName(job.kind)), PgParam::Text(job.parent),
       PgParam::Binary(job.spec.SerializeAsString()), PgParam::Int(job.state), Real(job.progress),
       PgParam::Binary(job.metrics.SerializeAsString()),
       PgParam::Binary(job.result.SerializeAsString()), PgParam::Int(job.error_code),
       PgParam::Text(job.error), PgParam::Int(job.create_time_ms), PgParam::Int(job.start_time_ms),
       PgParam::Int(job.end_time_ms), PgParam::Int(job.version), artifact_param});
  if (!inserted.ok()) return WithContext(inserted.status(), "insert");
  if (inserted->rows() == 0) {
    return absl::AlreadyExistsError(absl::StrCat("job id ", job.id, " is taken"));
  }
  job.sequence = inserted->int64(0, 0);
  for (const std::string& ref : refs) {
    absl::StatusOr<PgResult> link = (*conn)->Exec(
        "INSERT INTO job_refs (ref_id, job_id) VALUES ($1, $2) ON CONFLICT DO NOTHING",
        {PgParam::Text(ref), PgParam::Text(job.id)});
    if (!link.ok()) return WithContext(link.status(), "reference");
  }
  if (absl::Status s = Notify(**conn, job.state == v1::QUEUED ? "queued" : "changed", job.id);
      !s.ok()) {
    return WithContext(s, "notify");
  }
  if (absl::Status s = tx.Commit(); !s.ok()) return WithContext(s, "commit insert");
  return job;
}

absl::StatusOr<JobRecord> PgJobStore::Get(const std::string& id, bool full) {
  absl::StatusOr<PgPool::Lease> conn = pool_.Acquire();
  if (!conn.ok()) return conn.status();
  absl::StatusOr<PgResult> r =
      (*conn)->Exec(absl::StrCat("SELECT ", kColumns, " FROM jobs WHERE id = $2"),
                    {PgParam::Text(full ? "true" : "false"), PgParam::Text(id)});
  if (!r.ok()) return WithContext(r.status(), "get");
  if (r->rows() == 0) return absl::NotFoundError(absl::StrCat("job '", id, "' not found"));
  return RowToJob(*r, 0);
}

absl::StatusOr<JobPage> PgJobStore::List(const JobFilter& filter) {
  std::vector<PgParam> params = {PgParam::Text(filter.full ? "true" : "false"),
                                 PgParam::Int(filter.after_sequence)};
  std::string where = "seq > $2::bigint";
  if (filter.kind.has_value()) {
    params.push_back(PgParam::Text(JobKindName(*filter.kind)));
    absl::StrAppend(&where, " AND kind = $", params.size());
  }
  if (filter.state != v1::JOB_STATE_UNSPECIFIED) {
    params.push_back(PgParam::Int(filter.state));
    absl::StrAppend(&where, " AND state = $", params.size(), "::int");
  }
  if (!filter.parent.empty()) {
    params.push_back(PgParam::Text(filter.parent));
    absl::StrAppend(&where, " AND parent = $", params.size());
  }
  const int limit = std::max(filter.limit, 1);
  // One row more than the page tells whether another page follows.
  params.push_back(PgParam::Int(static_cast<int64_t>(limit) + 1));
  const std::string sql = absl::StrCat("SELECT ", kColumns, " FROM jobs WHERE ", where,
                                       " ORDER BY seq LIMIT $", params.size(), "::bigint");
  absl::StatusOr<PgPool::Lease> conn = pool_.Acquire();
  if (!conn.ok()) return conn.status();
  absl::StatusOr<PgResult> r = (*conn)->Exec(sql, params);
  if (!r.ok()) return WithContext(r.status(), "list");
  JobPage page;
  size_t bytes = 0;
  for (int row = 0; row < r->rows(); ++row) {
    if (static_cast<int>(page.jobs.size()) >= limit ||
        (!page.jobs.empty() && bytes >= filter.max_bytes)) {
      page.next_after = page.jobs.back().sequence;
      break;
    }
    bytes += RowBytes(*r, row);
    absl::StatusOr<JobRecord> job = RowToJob(*r, row);
    if (!job.ok()) return job.status();
    page.jobs.push_back(*std::move(job));
  }
  return page;
}

absl::StatusOr<std::optional<JobRecord>> PgJobStore::ClaimNext(
    const std::vector<std::string>& kinds, const std::string& owner) {
  if (kinds.empty()) return std::optional<JobRecord>();
  // Kind names are identifiers from the registry; the array literal quotes each anyway.
  std::vector<std::string> quoted;
  for (const std::string& k : kinds) quoted.push_back(absl::StrCat("\"", k, "\""));
  absl::StatusOr<PgPool::Lease> conn = pool_.Acquire();
  if (!conn.ok()) return conn.status();
  // One statement, so one transaction: the claim and its notification commit together.
  absl::StatusOr<PgResult> r = (*conn)->Exec(
      absl::StrCat(
          "WITH claimed AS (UPDATE jobs SET state = ", S(v1::RUNNING),
          ", start_time_ms = $3::bigint, lease_epoch = lease_epoch + 1, lease_owner = $2, "
          "lease_expires_at = now() + $4::bigint * interval '1 millisecond', "
          "attempt = attempt + 1, cancel_requested = false, run_after = NULL, "
          "version = version + 1 WHERE id = (SELECT id FROM jobs WHERE state = ",
          S(v1::QUEUED),
          " AND kind = ANY($1::text[]) AND (run_after IS NULL OR run_after <= now()) ORDER BY "
          "seq FOR UPDATE SKIP LOCKED LIMIT 1) RETURNING ",
          kAllColumns, ") SELECT claimed.*, pg_notify('", kChannel,
          "', 'changed:' || claimed.id) FROM claimed"),
      {PgParam::Text(absl::StrCat("{", absl::StrJoin(quoted, ","), "}")), PgParam::Text(owner),
       PgParam::Int(NowMs()), PgParam::Int(options_.lease_ttl.count())});
  if (!r.ok()) return WithContext(r.status(), "claim");
  if (r->rows() == 0) return std::optional<JobRecord>();
  absl::StatusOr<JobRecord> job = RowToJob(*r, 0);
  if (!job.ok()) return job.status();
  return std::optional<JobRecord>(*std::move(job));
}

absl::StatusOr<bool> PgJobStore::Renew(const std::string& id, int64_t epoch) {
  absl::StatusOr<PgPool::Lease> conn = pool_.Acquire();
  if (!conn.ok()) return conn.status();
  absl::StatusOr<PgResult> r = (*conn)->Exec(
      absl::StrCat("UPDATE jobs SET lease_expires_at = now() + $3::bigint * interval '1 "
                   "millisecond' WHERE id = $1 AND lease_epoch = $2::bigint AND state = ",
                   S(v1::RUNNING), " RETURNING cancel_requested"),
      {PgParam::Text(id), PgParam::Int(epoch), PgParam::Int(options_.lease_ttl.count())});
  if (!r.ok()) return WithContext(r.status(), "renew");
  if (r->rows() == 0) return LostClaim(id, epoch);
  return r->text(0, 0) == "t";
}

absl::Status PgJobStore::SaveProgress(const JobRecord& job, int64_t epoch) {
  absl::StatusOr<PgPool::Lease> conn = pool_.Acquire();
  if (!conn.ok()) return conn.status();
  absl::StatusOr<PgResult> r = (*conn)->Exec(
      absl::StrCat("WITH saved AS (UPDATE jobs SET progress = $1::double precision, metrics = "
                   "$2::bytea, version = $3::bigint WHERE id = $4 AND lease_epoch = $5::bigint "
                   "AND state = ",
                   S(v1::RUNNING), " RETURNING id) SELECT pg_notify('", kChannel,
                   "', 'changed:' || saved.id) FROM saved"),
      {Real(job.progress), PgParam::Binary(job.metrics.SerializeAsString()),
       PgParam::Int(job.version), PgParam::Text(job.id), PgParam::Int(epoch)});
  if (!r.ok()) return WithContext(r.status(), "progress");
  if (r->rows() == 0) return LostClaim(job.id, epoch);
  return absl::OkStatus();
}

absl::Status PgJobStore::Finish(const JobRecord& job, int64_t epoch,
                                const std::optional<std::string>& artifact) {
  absl::StatusOr<PgPool::Lease> conn = pool_.Acquire();
  if (!conn.ok()) return conn.status();
  Transaction tx(**conn);
  if (!tx.begun().ok()) return tx.begun();
  PgParam artifact_param = PgParam::Null();
  if (artifact.has_value()) {
    artifact_param = PgParam::Binary(*artifact);
    absl::StatusOr<PgResult> a = (*conn)->Exec(
        "INSERT INTO artifacts (sha256, size, data) VALUES (sha256($1::bytea), "
        "length($1::bytea), $1::bytea) ON CONFLICT (sha256) DO NOTHING",
        {artifact_param});
    if (!a.ok()) return WithContext(a.status(), "artifact");
  }
  absl::StatusOr<PgResult> r = (*conn)->Exec(
      absl::StrCat("UPDATE jobs SET state = $1::int, progress = $2::double precision, metrics = "
                   "$3::bytea, result = $4::bytea, error_code = $5::int, error_message = $6, "
                   "end_time_ms = $7::bigint, version = $8::bigint, lease_owner = '', "
                   "lease_expires_at = NULL, cancel_requested = false, artifact = "
                   "sha256($11::bytea) WHERE id = $9 AND lease_epoch = $10::bigint AND state = ",
                   S(v1::RUNNING)),
      {PgParam::Int(job.state), Real(job.progress),
       PgParam::Binary(job.metrics.SerializeAsString()),
       PgParam::Binary(job.result.SerializeAsString()), PgParam::Int(job.error_code),
       PgParam::Text(job.error), PgParam::Int(job.end_time_ms), PgParam::Int(job.version),
       PgParam::Text(job.id), PgParam::Int(epoch), artifact_param});
  if (!r.ok()) return WithContext(r.status(), "finish");
  // Fencing: a run that lost its claim commits nothing, not even its artifact.
  if (r->affected() == 0) return LostClaim(job.id, epoch);
  if (absl::StatusOr<PgResult> c =
          (*conn)->Exec("DELETE FROM checkpoints WHERE job_id = $1", {PgParam::Text(job.id)});
      !c.ok()) {
    return WithContext(c.status(), "checkpoint removal");
  }
  if (absl::Status s = Notify(**conn, "changed", job.id); !s.ok()) return WithContext(s, "notify");
  if (absl::Status s = tx.Commit(); !s.ok()) return WithContext(s, "commit finish");
  return absl::OkStatus();
}

absl::Status PgJobStore::SaveCheckpoint(const std::string& id, int64_t epoch,
                                        const std::string& bytes) {
  absl::StatusOr<PgPool::Lease> conn = pool_.Acquire();
  if (!conn.ok()) return conn.status();
  absl::StatusOr<PgResult> r = (*conn)->Exec(
      absl::StrCat("INSERT INTO checkpoints (job_id, epoch, sha256, data) SELECT id, lease_epoch, "
                   "sha256($3::bytea), $3::bytea FROM jobs WHERE id = $1 AND lease_epoch = "
                   "$2::bigint AND state = ",
                   S(v1::RUNNING),
                   " ON CONFLICT (job_id) DO UPDATE SET epoch = EXCLUDED.epoch, sha256 = "
                   "EXCLUDED.sha256, data = EXCLUDED.data"),
      {PgParam::Text(id), PgParam::Int(epoch), PgParam::Binary(bytes)});
  if (!r.ok()) return WithContext(r.status(), "checkpoint");
  if (r->affected() == 0) return LostClaim(id, epoch);
  return absl::OkStatus();
}

absl::StatusOr<std::optional<std::string>> PgJobStore::LoadCheckpoint(const std::string& id) {
  absl::StatusOr<PgPool::Lease> conn = pool_.Acquire();
  if (!conn.ok()) return conn.status();
  absl::StatusOr<PgResult> r =
      (*conn)->Exec("SELECT data, sha256(data) = sha256 FROM checkpoints WHERE job_id = $1",
                    {PgParam::Text(id)}, /*binary_results=*/true);
  if (!r.ok()) return WithContext(r.status(), "checkpoint read");
  if (r->rows() == 0) return std::optional<std::string>();
  if (r->text(0, 1) != std::string(1, '\x01')) {
    return absl::DataLossError(absl::StrCat("checkpoint of job '", id,
                                            "' is damaged: its bytes no longer match their "
                                            "SHA-256"));
  }
  return std::optional<std::string>(r->text(0, 0));
}

absl::StatusOr<JobRecord> PgJobStore::Cancel(const std::string& id) {
  {
    absl::StatusOr<PgPool::Lease> conn = pool_.Acquire();
    if (!conn.ok()) return conn.status();
    const std::string queued = S(v1::QUEUED);
    const std::string running = S(v1::RUNNING);
    // SET expressions see the row as it was: a queued job ends, a running one is marked.
    absl::StatusOr<PgResult> r = (*conn)->Exec(
        absl::StrCat(
            "WITH c AS (UPDATE jobs SET state = CASE WHEN state = ", queued, " THEN ",
            S(v1::CANCELLED), " ELSE state END, error_code = CASE WHEN state = ", queued,
            " THEN 1 ELSE error_code END, error_message = CASE WHEN state = ", queued,
            " THEN 'cancelled before it started' ELSE error_message END, end_time_ms = CASE "
            "WHEN state = ",
            queued, " THEN $2::bigint ELSE end_time_ms END, cancel_requested = (state = ", running,
            "), version = version + 1 WHERE id = $1 AND state IN (", queued, ", ", running,
            ") RETURNING id, state) SELECT pg_notify('", kChannel, "', CASE WHEN c.state = ",
            running, " THEN 'cancel:' ELSE 'changed:' END || c.id) FROM c"),
        {PgParam::Text(id), PgParam::Int(NowMs())});
    if (!r.ok()) return WithContext(r.status(), "cancel");
  }
  return Get(id, /*full=*/true);
}

absl::StatusOr<int> PgJobStore::RequeueRunning() {
  absl::StatusOr<PgPool::Lease> conn = pool_.Acquire();
  if (!conn.ok()) return conn.status();
  // Runs marked for cancellation end CANCELLED; the others are re-queued.
  absl::StatusOr<PgResult> r = (*conn)->Exec(
      absl::StrCat("WITH q AS (UPDATE jobs SET state = CASE WHEN cancel_requested THEN ",
                   S(v1::CANCELLED), " ELSE ", S(v1::QUEUED), " END, ", EndIfCancelRequested(1),
                   ", lease_owner = '', lease_expires_at = NULL, cancel_requested = false, "
                   "version = version + 1 WHERE state = ",
                   S(v1::RUNNING), " RETURNING id, state) SELECT pg_notify('", kChannel,
                   "', CASE WHEN q.state = ", S(v1::QUEUED),
                   " THEN 'queued:' ELSE 'changed:' END || q.id), q.state FROM q"),
      {PgParam::Int(NowMs())});
  if (!r.ok()) return WithContext(r.status(), "requeue");
  int requeued = 0;
  for (int i = 0; i < r->rows(); ++i) requeued += r->int64(i, 1) == v1::QUEUED ? 1 : 0;
  return requeued;
}

absl::StatusOr<int> PgJobStore::ReapExpired(int max_attempts) {
  absl::StatusOr<PgPool::Lease> conn = pool_.Acquire();
  if (!conn.ok()) return conn.status();
  const std::string fail = "j.attempt >= $1::int";
  // SKIP LOCKED: a job whose row another replica is writing (a late renewal, a finish) is left
  // for the next round.
  absl::StatusOr<PgResult> r = (*conn)->Exec(
      absl::StrCat(
          "WITH expired AS (SELECT id FROM jobs WHERE state = ", S(v1::RUNNING),
          " AND lease_expires_at < now() FOR UPDATE SKIP LOCKED), reaped AS (UPDATE jobs j SET "
          "state = CASE WHEN j.cancel_requested THEN ",
          S(v1::CANCELLED), " WHEN ", fail, " THEN ", S(v1::FAILED), " ELSE ", S(v1::QUEUED),
          " END, error_code = CASE WHEN j.cancel_requested THEN ",
          static_cast<int>(absl::StatusCode::kCancelled), " WHEN ", fail, " THEN ",
          static_cast<int>(absl::StatusCode::kAborted),
          " ELSE 0 END, error_message = CASE WHEN j.cancel_requested THEN '", kCancelledAtRestart,
          "' WHEN ", fail,
          " THEN 'its server stopped renewing its lease (crashed, paused or cut off) on each of "
          "' || j.attempt || ' attempts; max_attempts is ' || $1::int ELSE '' END, end_time_ms "
          "= CASE WHEN j.cancel_requested OR ",
          fail, " THEN $2::bigint ELSE 0 END, progress = CASE WHEN j.cancel_requested OR ", fail,
          " THEN j.progress ELSE 0 END, metrics = CASE WHEN j.cancel_requested OR ", fail,
          " THEN j.metrics END, start_time_ms = CASE WHEN j.cancel_requested OR ", fail,
          " THEN j.start_time_ms ELSE 0 END, lease_owner = '', lease_expires_at = NULL, "
          "cancel_requested = false, "
          "run_after = now() + j.attempt * $3::bigint * interval '1 millisecond', version = "
          "j.version + 1 FROM expired WHERE j.id = expired.id RETURNING j.id, j.state) SELECT "
          "pg_notify('",
          kChannel, "', CASE WHEN reaped.state = ", S(v1::QUEUED),
          " THEN 'queued:' ELSE 'changed:' END || reaped.id) FROM reaped"),
      {PgParam::Int(max_attempts), PgParam::Int(NowMs()),
       PgParam::Int(options_.retry_backoff.count())});
  if (!r.ok()) return WithContext(r.status(), "reap");
  return r->rows();
}

absl::Status PgJobStore::Release(const std::string& id, int64_t epoch) {
  absl::StatusOr<PgPool::Lease> conn = pool_.Acquire();
  if (!conn.ok()) return conn.status();
  absl::StatusOr<PgResult> r = (*conn)->Exec(
      absl::StrCat("WITH q AS (UPDATE jobs SET state = CASE WHEN cancel_requested THEN ",
                   S(v1::CANCELLED), " ELSE ", S(v1::QUEUED), " END, ", EndIfCancelRequested(3),
                   ", lease_owner = '', lease_expires_at = NULL, cancel_requested = false, "
                   "attempt = greatest(attempt - 1, 0), version = version + 1 WHERE id = $1 AND "
                   "lease_epoch = $2::bigint AND state = ",
                   S(v1::RUNNING), " RETURNING id, state) SELECT pg_notify('", kChannel,
                   "', CASE WHEN q.state = ", S(v1::QUEUED),
                   " THEN 'queued:' ELSE 'changed:' END || q.id) FROM q"),
      {PgParam::Text(id), PgParam::Int(epoch), PgParam::Int(NowMs())});
  if (!r.ok()) return WithContext(r.status(), "release");
  if (r->rows() == 0) return LostClaim(id, epoch);
  return absl::OkStatus();
}

absl::Status PgJobStore::Delete(const std::string& id) {
  absl::StatusOr<PgPool::Lease> conn = pool_.Acquire();
  if (!conn.ok()) return conn.status();
  Transaction tx(**conn);
  if (!tx.begun().ok()) return tx.begun();
  absl::StatusOr<PgResult> job =
      (*conn)->Exec("SELECT state FROM jobs WHERE id = $1 FOR UPDATE", {PgParam::Text(id)});
  if (!job.ok()) return WithContext(job.status(), "delete");
  if (job->rows() == 0) return absl::NotFoundError(absl::StrCat("job '", id, "' not found"));
  JobRecord probe;
  probe.state = static_cast<v1::JobState>(job->int64(0, 0));
  if (!probe.done()) {
    return absl::FailedPreconditionError(
        absl::StrCat("job '", id, "' is ", JobStateName(probe.state), "; cancel it first"));
  }
  // A pipeline reads its children's results until it ends: a child goes only after its parent.
  absl::StatusOr<PgResult> parent = (*conn)->Exec(
      "SELECT p.id, p.state FROM jobs c JOIN jobs p ON p.id = c.parent WHERE c.id = $1",
      {PgParam::Text(id)});
  if (!parent.ok()) return WithContext(parent.status(), "parent check");
  if (parent->rows() > 0) {
    JobRecord owner;
    owner.state = static_cast<v1::JobState>(parent->int64(0, 1));
    if (!owner.done()) {
      return absl::FailedPreconditionError(absl::StrCat(
          "job '", id, "' is a child of pipeline ", parent->text(0, 0), ", which is ",
          JobStateName(owner.state), " and still reads it; delete it once the pipeline has ended"));
    }
  }
  absl::StatusOr<PgResult> users =
      (*conn)->Exec("SELECT job_id FROM job_refs WHERE ref_id = $1 LIMIT 1", {PgParam::Text(id)});
  if (!users.ok()) return WithContext(users.status(), "reference check");
  if (users->rows() > 0) {
    return absl::FailedPreconditionError(absl::StrCat(
        "job '", id, "' is used by job ", users->text(0, 0), "; delete that one first"));
  }
  for (const char* sql :
       {"WITH gone AS (DELETE FROM jobs WHERE id = $1 RETURNING artifact) DELETE FROM artifacts "
        "a USING gone WHERE a.sha256 = gone.artifact AND NOT EXISTS (SELECT 1 FROM jobs j WHERE "
        "j.artifact = gone.artifact AND j.id <> $1)",
        "DELETE FROM job_refs WHERE job_id = $1", "DELETE FROM checkpoints WHERE job_id = $1"}) {
    absl::StatusOr<PgResult> r = (*conn)->Exec(sql, {PgParam::Text(id)});
    if (!r.ok()) return WithContext(r.status(), "delete");
  }
  if (absl::Status s = Notify(**conn, "changed", id); !s.ok()) return WithContext(s, "notify");
  return tx.Commit();
}

absl::Status PgJobStore::Ping() {
  absl::StatusOr<PgPool::Lease> conn = pool_.Acquire();
  if (!conn.ok()) return conn.status();
  return (*conn)->Run("SELECT 1");
}

void PgJobStore::SetListener(std::function<void(const JobEvent&)> listener) {
  std::lock_guard<std::mutex> lock(listener_mu_);
  listener_ = std::move(listener);
}

absl::StatusOr<std::unique_ptr<PgConnection>> PgJobStore::Listen() const {
  absl::StatusOr<std::unique_ptr<PgConnection>> conn = PgConnection::Open(options_.target);
  if (!conn.ok()) return conn.status();
  if (absl::Status s = (*conn)->Run(absl::StrCat("LISTEN ", kChannel)); !s.ok()) return s;
  return conn;
}

void PgJobStore::ListenLoop(std::shared_ptr<PgConnection> conn) {
  bool was_down = false;
  while (!stop_) {
    if (conn == nullptr || !conn->healthy()) {
      conn.reset();
      absl::StatusOr<std::unique_ptr<PgConnection>> opened = Listen();
      const absl::Status listening = opened.status();
      if (!listening.ok()) {
        if (!was_down) spdlog::warn("job store notifications: {}", listening.ToString());
        was_down = true;
        for (int i = 0; i < 10 && !stop_; ++i) {
          std::this_thread::sleep_for(std::chrono::milliseconds(100));
        }
        continue;
      }
      conn = std::shared_ptr<PgConnection>(std::move(*opened));
      if (was_down) {
        spdlog::info("job store notifications: listening again");
        // Whatever happened meanwhile went unheard: everyone looks again.
        std::lock_guard<std::mutex> lock(listener_mu_);
        if (listener_) {
          listener_({JobEvent::Kind::kQueued, ""});
        }
      }
      was_down = false;
    }
    pollfd fd{PQsocket(conn->raw()), POLLIN, 0};
    if (fd.fd < 0 || poll(&fd, 1, 200) < 0) continue;
    if (PQconsumeInput(conn->raw()) == 0) continue;  // broken: healthy() is false now
    while (PGnotify* n = PQnotifies(conn->raw())) {
      const std::string payload = n->extra != nullptr ? n->extra : "";
      PQfreemem(n);
      const size_t colon = payload.find(':');
      if (colon == std::string::npos) continue;
      const std::string event = payload.substr(0, colon);
      JobEvent e{JobEvent::Kind::kChanged, payload.substr(colon + 1)};
      if (event == "queued") e.kind = JobEvent::Kind::kQueued;
      if (event == "cancel") e.kind = JobEvent::Kind::kCancelled;
      std::lock_guard<std::mutex> lock(listener_mu_);
      if (listener_) listener_(e);
    }
  }
}

absl::Status PgJobStore::PutEnv(const StoredEnv& env) {
  absl::StatusOr<PgPool::Lease> conn = pool_.Acquire();
  if (!conn.ok()) return conn.status();
  absl::StatusOr<PgResult> r = (*conn)->Exec(
      "INSERT INTO envs (id, target, ppo_preset, description, create_time_ms) VALUES ($1, $2, "
      "$3, $4, $5) ON CONFLICT (id) DO UPDATE SET target = EXCLUDED.target, ppo_preset = "
      "EXCLUDED.ppo_preset, description = EXCLUDED.description, create_time_ms = "
      "EXCLUDED.create_time_ms",
      {PgParam::Text(env.id), PgParam::Text(env.target), PgParam::Text(env.ppo_preset),
       PgParam::Binary(env.description), PgParam::Int(env.create_time_ms)});
  if (!r.ok()) return WithContext(r.status(), "environment insert");
  return absl::OkStatus();
}

absl::Status PgJobStore::DeleteEnv(const std::string& id) {
  absl::StatusOr<PgPool::Lease> conn = pool_.Acquire();
  if (!conn.ok()) return conn.status();
  absl::StatusOr<PgResult> r = (*conn)->Exec("DELETE FROM envs WHERE id = $1", {PgParam::Text(id)});
  if (!r.ok()) return WithContext(r.status(), "environment delete");
  if (r->affected() == 0) {
    return absl::NotFoundError(absl::StrCat("no registered environment '", id, "'"));
  }
  return absl::OkStatus();
}

absl::StatusOr<std::vector<StoredEnv>> PgJobStore::ListEnvs() {
  absl::StatusOr<PgPool::Lease> conn = pool_.Acquire();
  if (!conn.ok()) return conn.status();
  // Binary results for the bytea column; every other column is text (the same bytes either way).
  absl::StatusOr<PgResult> r = (*conn)->Exec(
      "SELECT id, target, ppo_preset, description, create_time_ms::text FROM envs ORDER BY id", {},
      /*binary_results=*/true);
  if (!r.ok()) return WithContext(r.status(), "environment list");
  std::vector<StoredEnv> out;
  for (int row = 0; row < r->rows(); ++row) {
    int64_t ms = 0;
    if (!absl::SimpleAtoi(r->text(row, 4), &ms)) {
      return absl::DataLossError("environment list: bad create_time_ms");
    }
    out.push_back({r->text(row, 0), r->text(row, 1), r->text(row, 2), r->text(row, 3), ms});
  }
  return out;
}

}  // namespace xrl::server
