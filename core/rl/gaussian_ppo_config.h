// Hyperparameters of PPO with a Gaussian policy (continuous actions): the shared PPO fields plus
// the distribution's, with RL Baselines3 Zoo's presets and xrl's tuned ones.
#ifndef XRL_CORE_RL_GAUSSIAN_PPO_CONFIG_H_
#define XRL_CORE_RL_GAUSSIAN_PPO_CONFIG_H_

#include <nlohmann/json.hpp>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/rl/ppo_config.h"

namespace xrl::rl {

struct GaussianPpoConfig {
  // Every shared hyperparameter, with PpoConfig's meaning and ranges; ppo.env_id must be a
  // continuous-action environment (Pendulum-v1, MountainCarContinuous-v0).
  PpoConfig ppo;
  // Initial log standard deviation (natural log), range [-20, 2]. Without gSDE one learnable
  // value per action component (state-independent, SB3's default policy); with gSDE one per
  // (latent feature, action component) weight.
  double log_std_init = 0.0;
  // Generalised State-Dependent Exploration (SB3's formulation, full_std, no expln, features not
  // learnt through the noise): the action noise is latent(s) . E with a weight matrix
  // E ~ N(0, exp(log_std)^2) drawn at the start of every rollout and, when sde_sample_freq > 0,
  // every sde_sample_freq steps; so sigma(s)^2 = latent(s)^2 . exp(log_std)^2 + 1e-6.
  bool use_sde = false;
  // -1 (only at rollout starts) or 1..1000000 steps.
  int sde_sample_freq = -1;
  // Orthogonal initialisation (gains sqrt 2 hidden, 0.01 policy output, 1 value output); false
  // keeps PyTorch's default uniform fan-in initialisation, as SB3's ortho_init=False.
  bool ortho_init = true;

  // InvalidArgumentError naming the first out-of-range field and its allowed range.
  absl::Status Validate() const;
  bool operator==(const GaussianPpoConfig&) const = default;
};

// RL Baselines3 Zoo's tuned hyperparameters (rl-baselines3-zoo hyperparams/ppo.yml), exactly:
// Pendulum-v1: 4 envs, 1e5 steps, n_steps 1024, batch 64, gamma 0.9, gae 0.95, lr 1e-3 constant,
// 10 epochs, clip 0.2 constant, gSDE with sde_sample_freq 4.
// MountainCarContinuous-v0: VecNormalize (obs and reward), 1 env, 2e4 steps, n_steps 8, batch
// 256 (SB3 takes the whole 8-step rollout: batch_size 8 here), gamma 0.9999, gae 0.9,
// lr 7.77e-5, ent 0.00429, clip 0.1, 10 epochs, vf 0.19, max_grad_norm 5, gSDE,
// log_std_init -3.29, no orthogonal init. Other ids: NotFoundError, or InvalidArgumentError for a
// discrete-action environment.
absl::StatusOr<GaussianPpoConfig> GaussianPpoZooPreset(const std::string& env_id);

// xrl's default: the Zoo preset with the changes that make every seed reach the quality targets
// (Pendulum-v1 >= -200, MountainCarContinuous-v0 >= 90 over 100 episodes; bench/RESULTS.md).
// Pendulum-v1 is the Zoo preset unchanged (-165, -158, -152 on seeds 0-2). MountainCarContinuous-v0
// keeps the best of checkpoints evaluated every 1,000 steps on 50 episodes (seeds 50000+, disjoint
// from the evaluation's 10000+): the Zoo's final policy is unstable, 91.6, 61.4, 91.8, 56.1, 96.0
// on seeds 0-4 (one seed in two never settles on a reliable pump, and training for 5e4 steps
// instead makes it worse: -99.9 and -89.2 on seeds 1 and 4), while its best checkpoint scores
// 93.2, 97.3, 97.7, 90.5, 96.6.
absl::StatusOr<GaussianPpoConfig> GaussianPpoPreset(const std::string& env_id);

// PpoConfig's keys plus "log_std_init", "use_sde", "sde_sample_freq", "ortho_init" in one object.
nlohmann::json ToJson(const GaussianPpoConfig& config);
// Overrides the fields present (ToJson's keys); an unknown key or a wrong type is an
// InvalidArgumentError naming it, and leaves *config unchanged. Does not validate ranges.
absl::Status ApplyJson(const nlohmann::json& j, GaussianPpoConfig* config);

}  // namespace xrl::rl

#endif  // XRL_CORE_RL_GAUSSIAN_PPO_CONFIG_H_
