// Environments registered at run time (EnvironmentService.AddEnv / RemoveEnv): the allow-list of
// provider targets, the Describe call, the job store's table (shared by every replica) and the
// process's envs::EnvRegistry, kept in step.
#ifndef XRL_SERVER_ENV_REGISTRATIONS_H_
#define XRL_SERVER_ENV_REGISTRATIONS_H_

#include <chrono>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "core/envs/registry.h"
#include "server/job_store.h"
#include "server/remote_env.h"

namespace xrl::server {

struct EnvRegistrationOptions {
  // Provider targets xrld may dial, exactly as given to AddEnv ("HOST:PORT"); empty: none
  // (xrld --allow-env-target HOST:PORT[,...]).
  std::vector<std::string> allowed_targets;
  // Per-call deadline of every provider call (xrld --env-call-timeout).
  std::chrono::milliseconds call_timeout{10000};
};

// Thread-safe (the store and the registry are). `store` and `registry` must outlive it.
class EnvRegistrations {
 public:
  EnvRegistrations(JobStore* store, envs::EnvRegistry* registry, EnvRegistrationOptions options)
      : store_(store), registry_(registry), options_(std::move(options)) {}

  // Checks, describes, stores and registers `env_id` served at `target` (see AddEnv in
  // environment.proto for the errors). Returns the registered spec.
  absl::StatusOr<envs::EnvSpec> Add(const std::string& env_id, const std::string& target,
                                    const std::string& ppo_preset);
  // Removes it from the store and this process's registry.
  absl::Status Remove(const std::string& env_id);
  // Registers every stored environment in the registry (at startup) and installs the registry's
  // resolver, so an id registered by another replica later is found on first use.
  absl::Status LoadAll();
  // The stored environments' registry entries, ordered by id (for listings).
  absl::StatusOr<std::vector<envs::EnvEntry>> List() const;

 private:
  // The entry of a stored environment, or INVALID_ARGUMENT/DATA_LOSS for a damaged row.
  absl::StatusOr<envs::EnvEntry> EntryOf(const StoredEnv& stored) const;

  JobStore* store_;              // not owned
  envs::EnvRegistry* registry_;  // not owned
  EnvRegistrationOptions options_;
};

}  // namespace xrl::server

#endif  // XRL_SERVER_ENV_REGISTRATIONS_H_
