// A thin, Status-returning wrapper over one libpq connection, and a small pool of them.
//
// libpq directly rather than libpqxx: the store needs the raw socket of a LISTEN connection
// (PQsocket + PQconsumeInput + PQnotifies) and explicit control of reconnects, libpq reports
// errors as values (libpqxx throws, and no exception may cross a module boundary here), and it
// is one small C library with a stable API.
#ifndef XRL_SERVER_PG_CONNECTION_H_
#define XRL_SERVER_PG_CONNECTION_H_

#include <condition_variable>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"

struct pg_conn;
struct pg_result;

namespace xrl::server {

// Where and as whom to connect. `uri` is a libpq connection URI
// ("postgresql://USER@HOST:PORT/DB", "postgresql:///DB?host=/socket/dir"); the password, if any,
// comes from `password` (read from --store-password-file) or libpq's PGPASSFILE / ~/.pgpass,
// never from the URI on the command line.
struct PgTarget {
  std::string uri;
  std::optional<std::string> password;
  // For logs: the URI without any password.
  std::string Redacted() const;
};

// One query's rows. Values are text, except bytea columns selected in binary (ExecBinary).
class PgResult {
 public:
  explicit PgResult(pg_result* r);
  ~PgResult();
  PgResult(PgResult&& other) noexcept;
  PgResult& operator=(PgResult&&) = delete;
  PgResult(const PgResult&) = delete;

  int rows() const;
  bool is_null(int row, int col) const;
  std::string text(int row, int col) const;
  int64_t int64(int row, int col) const;
  double real(int row, int col) const;
  // Rows changed by an UPDATE/DELETE/INSERT.
  int64_t affected() const;

 private:
  pg_result* r_;
};

// A query parameter: text, binary (bytea) or SQL NULL.
struct PgParam {
  static PgParam Text(std::string v) { return {std::move(v), false, false}; }
  static PgParam Binary(std::string v) { return {std::move(v), true, false}; }
  static PgParam Int(int64_t v) { return {std::to_string(v), false, false}; }
  static PgParam Null() { return {"", false, true}; }
  std::string value;
  bool binary = false;
  bool null = false;
};

// Not thread-safe: one user at a time (the pool hands connections out exclusively).
class PgConnection {
 public:
  // UNAVAILABLE when the server cannot be reached or refuses the login.
  static absl::StatusOr<std::unique_ptr<PgConnection>> Open(const PgTarget& target);
  ~PgConnection();
  PgConnection(const PgConnection&) = delete;
  PgConnection& operator=(const PgConnection&) = delete;

  // Runs one statement with $1.. parameters. Results come back in text, or in binary when
  // `binary_results` (for bytea columns). UNAVAILABLE when the connection is broken (the caller
  // may Reset() and retry), ABORTED for a serialization failure or deadlock, INTERNAL otherwise.
  absl::StatusOr<PgResult> Exec(const std::string& sql, const std::vector<PgParam>& params = {},
                                bool binary_results = false);
  // A statement without parameters (several may be separated by ';').
  absl::Status Run(const std::string& sql);
  // True while the connection is usable.
  bool healthy() const;
  // Re-establishes a broken connection.
  absl::Status Reset();
  pg_conn* raw() { return conn_; }

 private:
  explicit PgConnection(pg_conn* conn) : conn_(conn) {}
  // Takes `raw` and maps its status (see Exec).
  absl::StatusOr<PgResult> Checked(pg_result* raw);
  pg_conn* conn_;
};

// A fixed-size pool; connections are created lazily and re-established when broken.
// Thread-safe.
class PgPool {
 public:
  PgPool(PgTarget target, int size) : target_(std::move(target)), size_(size) {}

  // A connection lent until the lease goes out of scope.
  class Lease {
   public:
    Lease(PgPool* pool, std::unique_ptr<PgConnection> conn) : pool_(pool), conn_(std::move(conn)) {}
    ~Lease();
    Lease(Lease&&) = default;
    PgConnection* operator->() { return conn_.get(); }
    PgConnection& operator*() { return *conn_; }

   private:
    PgPool* pool_;
    std::unique_ptr<PgConnection> conn_;
  };

  // UNAVAILABLE when no connection can be made.
  absl::StatusOr<Lease> Acquire();
  const PgTarget& target() const { return target_; }

 private:
  void Return(std::unique_ptr<PgConnection> conn);

  const PgTarget target_;
  const int size_;
  std::mutex mu_;
  std::condition_variable cv_;
  std::vector<std::unique_ptr<PgConnection>> idle_;  // guarded by mu_
  int out_ = 0;                                      // lent or being opened; guarded by mu_
};

}  // namespace xrl::server

#endif  // XRL_SERVER_PG_CONNECTION_H_
