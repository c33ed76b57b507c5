// The registered environments: Gymnasium ids, spaces, time limits, thresholds, names.
#ifndef XRL_CORE_ENVS_REGISTRY_H_
#define XRL_CORE_ENVS_REGISTRY_H_

#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/status/statusor.h"
#include "absl/synchronization/mutex.h"
#include "core/envs/batch_env.h"
#include "core/envs/env.h"
#include "core/envs/env_spec.h"

namespace xrl::envs {

// An environment registered at run time (e.g. one served by the user's own process): its spec and
// how to make instances of it. `spec` is the one the registry hands out; the factories receive
// the registry's copy, which outlives every instance.
struct EnvEntry {
  EnvSpec spec;
  // A new single instance. Required.
  std::function<absl::StatusOr<std::unique_ptr<Env>>(const EnvSpec&)> make_env;
  // A new batch of n sub-environments stepped by one call; optional (VectorEnv falls back to n
  // single instances).
  std::function<absl::StatusOr<std::unique_ptr<BatchEnv>>(const EnvSpec&, int n)> make_batch;
  // Where the environment comes from, for listings and reports (e.g. "remote 127.0.0.1:5000").
  std::string source;
};

// The built-in environments (fixed, compiled in) plus entries added at run time. Thread-safe.
// Specs handed out stay valid for the registry's lifetime, also after their entry is removed or
// replaced (a running job keeps its pointer): removed entries are kept, not freed.
class EnvRegistry {
 public:
  EnvRegistry() = default;
  EnvRegistry(const EnvRegistry&) = delete;
  EnvRegistry& operator=(const EnvRegistry&) = delete;

  // The process's registry, which the free functions below use. Never destroyed.
  static EnvRegistry& Global();

  // True for the ids of RegisteredEnvs() and ContinuousEnvs().
  static bool IsBuiltin(std::string_view id);

  // As FindEnv / MakeEnv below, over the built-ins and the run-time entries.
  absl::StatusOr<const EnvSpec*> Find(std::string_view id) const;
  absl::StatusOr<std::unique_ptr<Env>> Make(std::string_view id) const;
  // A batch of `n` sub-environments of a run-time entry that has make_batch; nullptr (OK) for a
  // built-in id or an entry without it; InvalidArgumentError for an unknown id.
  absl::StatusOr<std::unique_ptr<BatchEnv>> MakeBatch(std::string_view id, int n) const;

  // Adds or replaces the run-time entry `entry.spec.id`. InvalidArgumentError (nothing changed)
  // for a built-in id, an empty id or a missing make_env.
  absl::Status Add(EnvEntry entry);
  // Removes a run-time entry: NotFoundError if there is none, InvalidArgumentError for a built-in.
  absl::Status Remove(std::string_view id);
  // The run-time entries' specs and sources, ordered by id.
  std::vector<std::pair<EnvSpec, std::string>> RuntimeEntries() const;

  // Consulted (outside the lock) when an id is neither built-in nor registered: an entry it
  // returns is added and used (e.g. one registered by another server sharing the job store).
  // Set once, before use from several threads.
  using Resolver = std::function<std::optional<EnvEntry>(std::string_view id)>;
  void SetResolver(Resolver resolver);

 private:
  std::string KnownIds() const ABSL_SHARED_LOCKS_REQUIRED(mu_);
  // The run-time entry of `id`, asking the resolver on a miss; null if there is none.
  std::shared_ptr<const EnvEntry> Lookup(std::string_view id) const;

  Resolver resolver_;

  mutable absl::Mutex mu_;
  // Mutable: const lookups cache what the resolver answers.
  mutable std::map<std::string, std::shared_ptr<const EnvEntry>, std::less<>> entries_
      ABSL_GUARDED_BY(mu_);
  // Entries removed or replaced, kept so that their specs stay valid.
  std::vector<std::shared_ptr<const EnvEntry>> retired_ ABSL_GUARDED_BY(mu_);
};

// The discrete-action environments (the paper's), in a fixed order (CartPole-v1, MountainCar-v0,
// Acrobot-v1). The specs live for the whole program; pointers to them stay valid.
const std::vector<EnvSpec>& RegisteredEnvs();

// The continuous-action environments (Box action spaces), in a fixed order (Pendulum-v1,
// MountainCarContinuous-v0); same lifetime. Kept apart from RegisteredEnvs() so code written for
// discrete actions only ever lists discrete environments.
const std::vector<EnvSpec>& ContinuousEnvs();

// The spec of `id` (discrete or continuous, built-in or registered at run time in
// EnvRegistry::Global()), or InvalidArgumentError listing the known ids: an unknown id is bad
// input wherever it comes from (never NOT_FOUND, which is for stored things such as jobs and
// sessions). Callers that handle one kind of action check spec->continuous_actions().
absl::StatusOr<const EnvSpec*> FindEnv(std::string_view id);

// A new instance of `id` (discrete or continuous, as FindEnv) with its registered time limit, or
// InvalidArgumentError listing the known ids, or the run-time factory's error.
absl::StatusOr<std::unique_ptr<Env>> MakeEnv(std::string_view id);

}  // namespace xrl::envs

#endif  // XRL_CORE_ENVS_REGISTRY_H_
