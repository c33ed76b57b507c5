#include "server/server_stores.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <filesystem>

#include "absl/strings/str_cat.h"
#include "core/util/file_io.h"
#include "server/pg_job_store.h"
#include "server/scratch_dir.h"
#include "server/sqlite_job_store.h"

namespace xrl::server {

absl::StatusOr<PgTarget> StoreTarget(const ServerOptions& options) {
  PgTarget target;
  target.uri = options.store;
  if (!options.store_password_file.empty()) {
    absl::StatusOr<std::string> password = util::ReadFile(options.store_password_file);
    if (!password.ok()) {
      return absl::Status(password.status().code(),
                          absl::StrCat("--store-password-file: ", password.status().ToString()));
    }
    while (!password->empty() && (password->back() == '\n' || password->back() == '\r')) {
      password->pop_back();
    }
    target.password = *std::move(password);
  }
  return target;
}

absl::StatusOr<ServerStores> OpenServerStores(const ServerOptions& options,
                                              const std::string& data_dir) {
  ServerStores out;
  if (options.store.empty()) {
    absl::StatusOr<DataDirLock> lock = DataDirLock::Acquire(data_dir);
    if (!lock.ok()) return lock.status();
    out.data_dir_lock.emplace(*std::move(lock));
  }
  // Jobs and their artifacts persist under the data dir; unfinished jobs re-run after a restart.
  out.artifact_dir = data_dir + "/artifacts";
  std::error_code ec;
  std::filesystem::create_directories(out.artifact_dir, ec);
  if (ec) {
    return absl::InternalError(
        absl::StrCat("cannot create '", out.artifact_dir, "': ", ec.message()));
  }
  absl::StatusOr<std::string> scratch = MakeScratchDir(data_dir + "/scratch");
  if (!scratch.ok()) return absl::Status(scratch.status().code(), scratch.status().ToString());
  out.scratch_dir = *scratch;
  out.local_artifacts = std::make_unique<const LocalArtifactStore>(out.artifact_dir);
  out.artifacts = out.local_artifacts.get();
  if (options.store.empty()) {
    absl::StatusOr<std::unique_ptr<SqliteJobStore>> sqlite =
        SqliteJobStore::Open(data_dir + "/jobs.db", out.local_artifacts.get());
    if (!sqlite.ok()) return absl::Status(sqlite.status().code(), sqlite.status().ToString());
    out.jobs = *std::move(sqlite);
    return out;
  }
  PgStoreOptions pg;
  absl::StatusOr<PgTarget> target = StoreTarget(options);
  if (!target.ok()) return target.status();
  pg.target = *std::move(target);
  pg.lease_ttl = std::chrono::milliseconds(options.lease_ttl_ms);
  absl::StatusOr<std::unique_ptr<PgJobStore>> shared = PgJobStore::Open(pg);
  if (!shared.ok()) return absl::Status(shared.status().code(), shared.status().ToString());
  out.artifacts = (*shared)->artifacts();
  out.jobs = *std::move(shared);
  spdlog::info("job store: {} (shared; lease TTL {} ms)", pg.target.Redacted(),
               options.lease_ttl_ms);
  return out;
}

}  // namespace xrl::server
