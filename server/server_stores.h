// Where xrld keeps its jobs and artifacts, opened once at start: SQLite + artifact files in the
// data dir (one server, which holds the data dir's lock), or the PostgreSQL store of --store
// (shared by replicas). Also the scratch directory jobs write temporary files to.
#ifndef XRL_SERVER_SERVER_STORES_H_
#define XRL_SERVER_SERVER_STORES_H_

#include <memory>
#include <optional>
#include <string>

#include "absl/status/statusor.h"
#include "server/artifact_store.h"
#include "server/data_dir_lock.h"
#include "server/job_store.h"
#include "server/local_artifact_store.h"
#include "server/pg_connection.h"
#include "server/server_options.h"

namespace xrl::server {

// Owns what it opened; movable, not copyable. `artifacts` points into `local_artifacts` or the
// PostgreSQL store and lives as long as this.
struct ServerStores {
  // One server owns the data dir's job database: a second one would re-queue and run the first
  // one's running jobs (RequeueRunning). Held while this lives; the kernel drops it if xrld dies.
  // SQLite mode only.
  std::optional<DataDirLock> data_dir_lock;
  std::string artifact_dir;  // <data_dir>/artifacts
  std::string scratch_dir;   // this run's directory under <data_dir>/scratch
  std::unique_ptr<const LocalArtifactStore> local_artifacts;
  std::unique_ptr<JobStore> jobs;
  const ArtifactStore* artifacts = nullptr;
  bool shared() const { return data_dir_lock == std::nullopt; }
};

// Where --store points, with the password of --store-password-file (its first line), if any.
absl::StatusOr<PgTarget> StoreTarget(const ServerOptions& options);

// Opens the stores of `options` under `data_dir` (which exists). The error's message is what
// xrld logs before it exits: the lock held by another server, a directory it cannot create, a
// database it cannot open.
absl::StatusOr<ServerStores> OpenServerStores(const ServerOptions& options,
                                              const std::string& data_dir);

}  // namespace xrl::server

#endif  // XRL_SERVER_SERVER_STORES_H_
