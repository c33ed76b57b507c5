// Command-line configuration of xrld.
#ifndef XRL_SERVER_SERVER_OPTIONS_H_
#define XRL_SERVER_SERVER_OPTIONS_H_

#include <string>
#include <vector>

#include "absl/status/status.h"
#include "server/admission.h"
#include "server/session_manager.h"
#include "server/watch_limits.h"

namespace xrl::server {

struct ServerOptions {
  // gRPC listen address HOST:PORT; port 0 picks a free port.
  std::string listen = "127.0.0.1:50051";
  // Directory for persistent state; created if missing. Empty: DefaultDataDir().
  std::string data_dir;
  // If set, the chosen port is written here (atomically) once the server accepts connections.
  std::string port_file;
  // spdlog level name: trace, debug, info, warn, error, critical, off.
  std::string log_level = "info";
  SessionManagerOptions sessions;
  // If set, a file holding the bearer token every RPC but health checks must carry.
  std::string auth_token_file;
  // PEM certificate chain and private key: serve TLS instead of plaintext (both or neither).
  std::string tls_cert;
  std::string tls_key;
  // Job workers (0 = one per core) and the queue bound.
  int workers = 0;
  int max_queued_jobs = 1000;
  // Where jobs and artifacts live: empty for SQLite + files in data_dir (one server), or a libpq
  // URI "postgresql://USER@HOST:PORT/DB" (any number of servers sharing one database).
  std::string store;
  // A file holding the database password (else libpq's PGPASSFILE / ~/.pgpass, or none).
  std::string store_password_file;
  // "all" serves RPCs and runs jobs; "api" only serves RPCs; "worker" only runs jobs (it still
  // answers health checks). Anything but "all" needs a shared store.
  std::string role = "all";
  // Shared store: a claim lapses after this many ms without renewal (100..3600000); a job
  // whose server keeps dying fails after this many claims (1..100).
  int64_t lease_ttl_ms = 30000;
  int max_attempts = 3;
  // Training jobs save a checkpoint at most this often (seconds, 0..86400; 0: never), so a job
  // interrupted by a crash or restart resumes from it, ending with the same model bit for bit.
  double checkpoint_seconds = 30.0;
  // If set, HOST:PORT of the HTTP port (/metrics, the dashboard); off by default.
  std::string http;
  // If set (only with `http`), the HTTP port chosen is written here as port_file is, once the
  // HTTP server accepts connections.
  std::string http_port_file;
  // Bound on the gRPC server's threads (16..4096): each open call holds one (a WatchJob stream
  // for as long as it is watched), and calls beyond the bound get RESOURCE_EXHAUSTED instead of
  // a new thread.
  int max_rpc_threads = 256;
  // Bounds on WatchJob streams (--max-watch-streams, --max-watch-streams-per-client,
  // --max-watch-seconds), resolved against max_rpc_threads by Validate.
  WatchLimits watch;
  // What one job may cost (--max-job-steps, --max-dataset-rows, --max-rollout-bytes).
  AdmissionLimits admission;
  // Environment providers xrld may dial (--allow-env-target HOST:PORT[,...]); empty: none, so
  // EnvironmentService.AddEnv is refused with PERMISSION_DENIED naming the flag.
  std::vector<std::string> allowed_env_targets;
  // Deadline of each call to an environment provider, ms (--env-call-timeout, 100..600000):
  // a provider that does not answer within it fails the job with UNAVAILABLE.
  int64_t env_call_timeout_ms = 10000;

  absl::Status Validate() const;
};

// $XDG_DATA_HOME/xrl, else $HOME/.local/share/xrl, else ./xrl-data.
std::string DefaultDataDir();

}  // namespace xrl::server

#endif  // XRL_SERVER_SERVER_OPTIONS_H_
