// N sub-environments stepped by one call: what an injected, batched environment implementation
// (an environment served by another process, server/remote_env.h) provides to VectorEnv.
#ifndef XRL_CORE_ENVS_BATCH_ENV_H_
#define XRL_CORE_ENVS_BATCH_ENV_H_

#include <cstdint>
#include <optional>
#include <span>

#include "absl/status/status.h"
#include "core/envs/env.h"
#include "core/envs/env_spec.h"

namespace xrl::envs {

// Gymnasium semantics per sub-environment, the TimeLimit included (the implementation truncates at
// spec().max_episode_steps); no auto-reset. Buffers are the caller's: `obs` is row-major
// num_envs() x spec().obs_dim(). Not thread-safe. A failed call leaves the batch unusable: every
// later call returns the same error.
class BatchEnv {
 public:
  virtual ~BatchEnv() = default;

  // Lives as long as the batch.
  virtual const EnvSpec& spec() const = 0;
  virtual int num_envs() const = 0;

  // Resets the sub-environments `indices` (each in [0, num_envs()), no repeats; empty: all, in
  // order). `seeds` has one entry per reset sub-environment: a seed re-creates its generator
  // (reset(seed=...)), nullopt continues it. Writes each reset sub-environment's row of `obs`.
  virtual absl::Status Reset(std::span<const int> indices,
                             std::span<const std::optional<uint64_t>> seeds,
                             std::span<float> obs) = 0;

  // One step of every sub-environment: discrete `actions` (num_envs() values) or continuous ones
  // (num_envs() x action_dim(), row-major). Writes every row of `obs` and `results`
  // (num_envs() entries).
  virtual absl::Status Step(std::span<const int> actions, std::span<float> obs,
                            std::span<StepResult> results) = 0;
  virtual absl::Status Step(std::span<const float> actions, std::span<float> obs,
                            std::span<StepResult> results) = 0;
};

}  // namespace xrl::envs

#endif  // XRL_CORE_ENVS_BATCH_ENV_H_
