#include "server/pg_connection.h"

#include <libpq-fe.h>

#include <cstring>

#include "absl/strings/str_cat.h"

namespace xrl::server {
namespace {

std::string ErrorOf(pg_conn* conn) {
  std::string message = conn != nullptr ? PQerrorMessage(conn) : "out of memory";
  while (!message.empty() && (message.back() == '\n' || message.back() == ' ')) message.pop_back();
  return message;
}

}  // namespace

std::string PgTarget::Redacted() const {
  // postgresql://user:secret@host/db -> postgresql://user@host/db
  const size_t scheme = uri.find("://");
  const size_t at = uri.find('@');
  if (scheme == std::string::npos || at == std::string::npos || at < scheme) return uri;
  const size_t colon = uri.find(':', scheme + 3);
  if (colon == std::string::npos || colon > at) return uri;
  return uri.substr(0, colon) + uri.substr(at);
}

PgResult::PgResult(pg_result* r) : r_(r) {}
PgResult::~PgResult() { PQclear(r_); }
PgResult::PgResult(PgResult&& other) noexcept : r_(other.r_) { other.r_ = nullptr; }
int PgResult::rows() const { return PQntuples(r_); }
bool PgResult::is_null(int row, int col) const { return PQgetisnull(r_, row, col) != 0; }
std::string PgResult::text(int row, int col) const {
  return std::string(PQgetvalue(r_, row, col), static_cast<size_t>(PQgetlength(r_, row, col)));
}
int64_t PgResult::int64(int row, int col) const {
  return is_null(row, col) ? 0 : std::strtoll(PQgetvalue(r_, row, col), nullptr, 10);
}
double PgResult::real(int row, int col) const {
  return is_null(row, col) ? 0.0 : std::strtod(PQgetvalue(r_, row, col), nullptr);
}
int64_t PgResult::affected() const {
  const char* n = PQcmdTuples(r_);
  return n == nullptr || *n == '\0' ? 0 : std::strtoll(n, nullptr, 10);
}

absl::StatusOr<std::unique_ptr<PgConnection>> PgConnection::Open(const PgTarget& target) {
  // expand_dbname = 1: "dbname" holds the whole URI; a password given apart overrides it.
  std::vector<const char*> keys = {"dbname", "connect_timeout", "application_name"};
  std::vector<const char*> values = {target.uri.c_str(), "5", "xrld"};
  if (target.password.has_value()) {
    keys.push_back("password");
    values.push_back(target.password->c_str());
  }
  keys.push_back(nullptr);
  values.push_back(nullptr);
  pg_conn* conn = PQconnectdbParams(keys.data(), values.data(), /*expand_dbname=*/1);
  if (conn == nullptr || PQstatus(conn) != CONNECTION_OK) {
    const std::string message = ErrorOf(conn);
    PQfinish(conn);
    return absl::UnavailableError(
        absl::StrCat("cannot connect to ", target.Redacted(), ": ", message));
  }
  // Notices (e.g. "relation already exists, skipping") are not errors; keep them out of stderr.
  PQsetNoticeProcessor(
      conn, [](void*, const char*) {}, nullptr);
  return std::unique_ptr<PgConnection>(new PgConnection(conn));
}

PgConnection::~PgConnection() { PQfinish(conn_); }

bool PgConnection::healthy() const { return PQstatus(conn_) == CONNECTION_OK; }

absl::Status PgConnection::Reset() {
  PQreset(conn_);
  if (!healthy()) return absl::UnavailableError(absl::StrCat("reconnecting: ", ErrorOf(conn_)));
  return absl::OkStatus();
}

absl::StatusOr<PgResult> PgConnection::Exec(const std::string& sql,
                                            const std::vector<PgParam>& params,
                                            bool binary_results) {
  std::vector<const char*> values;
  std::vector<int> lengths;
  std::vector<int> formats;
  for (const PgParam& p : params) {
    values.push_back(p.null ? nullptr : p.value.data());
    lengths.push_back(static_cast<int>(p.value.size()));
    formats.push_back(p.binary ? 1 : 0);
  }
  pg_result* raw =
      PQexecParams(conn_, sql.c_str(), static_cast<int>(params.size()), nullptr, values.data(),
                   lengths.data(), formats.data(), binary_results ? 1 : 0);
  return Checked(raw);
}

absl::StatusOr<PgResult> PgConnection::Checked(pg_result* raw) {
  PgResult owned(raw);
  const ExecStatusType status = raw == nullptr ? PGRES_FATAL_ERROR : PQresultStatus(raw);
  if (status == PGRES_COMMAND_OK || status == PGRES_TUPLES_OK) return owned;
  if (!healthy()) {
    return absl::UnavailableError(absl::StrCat("database connection lost: ", ErrorOf(conn_)));
  }
  const char* state = raw == nullptr ? nullptr : PQresultErrorField(raw, PG_DIAG_SQLSTATE);
  const std::string message = raw == nullptr ? ErrorOf(conn_) : PQresultErrorMessage(raw);
  // 40001 serialization_failure, 40P01 deadlock_detected: retryable.
  if (state != nullptr && (std::strcmp(state, "40001") == 0 || std::strcmp(state, "40P01") == 0)) {
    return absl::AbortedError(absl::StrCat("database: ", message));
  }
  // Class 08 (connection exceptions) and 57P (operator intervention: shutdown) are outages.
  if (state != nullptr &&
      (std::strncmp(state, "08", 2) == 0 || std::strncmp(state, "57P", 3) == 0)) {
    return absl::UnavailableError(absl::StrCat("database unavailable: ", message));
  }
  return absl::InternalError(absl::StrCat("database: ", message));
}

absl::Status PgConnection::Run(const std::string& sql) {
  return Checked(PQexec(conn_, sql.c_str())).status();
}

PgPool::Lease::~Lease() {
  if (conn_ != nullptr) pool_->Return(std::move(conn_));
}

absl::StatusOr<PgPool::Lease> PgPool::Acquire() {
  std::unique_lock<std::mutex> lock(mu_);
  cv_.wait(lock, [&] { return !idle_.empty() || out_ < size_; });
  if (!idle_.empty()) {
    std::unique_ptr<PgConnection> conn = std::move(idle_.back());
    idle_.pop_back();
    ++out_;
    lock.unlock();
    if (!conn->healthy() && !conn->Reset().ok()) {
      // Dropped; a fresh one is tried next time.
      std::lock_guard<std::mutex> relock(mu_);
      --out_;
      cv_.notify_one();
      return absl::UnavailableError(
          absl::StrCat("database ", target_.Redacted(), " is unreachable"));
    }
    return Lease(this, std::move(conn));
  }
  ++out_;
  lock.unlock();
  absl::StatusOr<std::unique_ptr<PgConnection>> conn = PgConnection::Open(target_);
  if (!conn.ok()) {
    std::lock_guard<std::mutex> relock(mu_);
    --out_;
    cv_.notify_one();
    return conn.status();
  }
  return Lease(this, *std::move(conn));
}

void PgPool::Return(std::unique_ptr<PgConnection> conn) {
  std::lock_guard<std::mutex> lock(mu_);
  --out_;
  if (conn->healthy()) idle_.push_back(std::move(conn));
  cv_.notify_one();
}

}  // namespace xrl::server
