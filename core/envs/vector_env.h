// N copies of one environment stepped in lock step, with auto-reset (SB3 VecEnv semantics).
#ifndef XRL_CORE_ENVS_VECTOR_ENV_H_
#define XRL_CORE_ENVS_VECTOR_ENV_H_

#include <cstdint>
#include <memory>
#include <span>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "core/envs/batch_env.h"
#include "core/envs/env.h"
#include "core/util/byte_codec.h"

namespace xrl::envs {

// After a step in which environment i ended its episode (terminated or truncated), obs(i) already
// holds the first observation of its next episode and final_obs(i) keeps the last observation of
// the ended one (PPO bootstraps a truncated episode from it). Not thread-safe.
//
// An environment registered with a batch factory (EnvEntry::make_batch, e.g. one served by another
// process) is stepped through one BatchEnv: one call per Step, plus one reset call for the
// environments whose episode ended. Such a batch can fail: status() then holds the error, every
// later Step does nothing and reports terminated, and the caller stops at its next check.
class VectorEnv {
 public:
  // `num_envs` in [1, 4096]; errors name the field and range, or list the known ids.
  static absl::StatusOr<VectorEnv> Create(std::string_view env_id, int num_envs);

  int num_envs() const { return num_envs_; }
  int obs_dim() const { return obs_dim_; }
  const EnvSpec& spec() const { return *spec_; }
  // OK, or the first failure of a batched environment (sticky).
  const absl::Status& status() const { return status_; }

  // Resets environment i with seed `seed + i` (wrapping modulo 2^64), like SB3's VecEnv.seed.
  void Reset(uint64_t seed);

  // Steps every environment; `actions` has num_envs() valid actions (asserted).
  void Step(std::span<const int> actions);
  // Continuous-action environments: `actions` is row-major num_envs() x action_dim(), each row a
  // valid action (asserted; see Env::ValidateAction).
  void Step(std::span<const float> actions);
  int action_dim() const { return spec().action_dim(); }

  // Row-major num_envs() x obs_dim() current observations.
  std::span<const float> observations() const { return obs_; }
  std::span<const float> obs(int i) const { return {obs_.data() + i * obs_dim_, size_t(obs_dim_)}; }
  // Valid for environments whose episode ended in the last Step.
  std::span<const float> final_obs(int i) const {
    return {final_obs_.data() + i * obs_dim_, size_t(obs_dim_)};
  }
  // Results of the last Step for environment i.
  const StepResult& result(int i) const { return results_[i]; }
  // Precondition: not batched (environments from a batch factory have no single instances).
  Env& env(int i) { return *envs_[i]; }

  // Checkpoints: writes every environment's snapshot and the current observations; Restore reads
  // them back into a vector of the same environment and size (an error naming the mismatch
  // otherwise; the reader's status says when the bytes are damaged). A batched environment
  // cannot be restored (FailedPreconditionError saying so): it saves only its size. After Restore,
  // result() and final_obs() describe no step until the next Step.
  void Save(util::ByteWriter& out) const;
  absl::Status Restore(util::ByteReader& in);

 private:
  // Auto-reset after environment i's step that wrote its observation to obs(i).
  void AfterStep(int i);
  // Batched: the auto-reset of every environment whose episode ended in the last step.
  void AfterBatchStep();
  // Batched: records the first failure and marks every environment terminated.
  void Fail(absl::Status status);

  VectorEnv() = default;

  std::vector<std::unique_ptr<Env>> envs_;  // empty when batched
  std::unique_ptr<BatchEnv> batch_;         // null unless batched
  const EnvSpec* spec_ = nullptr;           // the registry's; lives for the program
  int num_envs_ = 0;
  int obs_dim_ = 0;
  absl::Status status_;
  // Batched: reset buffers reused by every step (no allocation per step).
  std::vector<int> done_;
  std::vector<std::optional<uint64_t>> done_seeds_;
  std::vector<float> obs_;
  std::vector<float> final_obs_;
  std::vector<StepResult> results_;
};

}  // namespace xrl::envs

#endif  // XRL_CORE_ENVS_VECTOR_ENV_H_
