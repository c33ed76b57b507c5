// PPO hyperparameters: a plain struct with defaults, per-environment presets, JSON mapping and
// validation.
#ifndef XRL_CORE_RL_PPO_CONFIG_H_
#define XRL_CORE_RL_PPO_CONFIG_H_

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace xrl::rl {

struct PpoConfig {
  // Registered environment id.
  std::string env_id = "CartPole-v1";
  // Environment steps to train for, summed over all environments. Range 1..1e9.
  int64_t total_timesteps = 100000;
  // Seeds the network initialisation, action sampling, mini-batch shuffling and the environments
  // (environment i is reset with seed + i).
  uint64_t seed = 0;
  // Parallel environments (1..1024) and steps per environment per rollout (1..100000).
  int num_envs = 8;
  int n_steps = 32;
  // Mini-batch size (1..num_envs*n_steps) and passes over each rollout (1..1000).
  int batch_size = 256;
  int n_epochs = 20;
  // Discount (0..1] and GAE lambda [0..1].
  double gamma = 0.98;
  double gae_lambda = 0.8;
  // Adam learning rate (0..1]; when linear_lr, it decays linearly to 0 over training.
  double learning_rate = 1e-3;
  bool linear_lr = true;
  // PPO clip range (0..1]; when linear_clip, it decays linearly to 0 over training.
  double clip_range = 0.2;
  bool linear_clip = true;
  // Loss coefficients (entropy >= 0, value > 0) and the global gradient-norm bound (> 0).
  double ent_coef = 0.0;
  double vf_coef = 0.5;
  double max_grad_norm = 0.5;
  // Normalise advantages per mini-batch (mean 0, unbiased std 1).
  bool normalize_advantage = true;
  // VecNormalize: running normalisation of observations (kept in the model) and of rewards
  // (training only); clip bounds > 0.
  bool normalize_obs = false;
  bool normalize_reward = false;
  double clip_obs = 10.0;
  double clip_reward = 10.0;
  // Hidden layer widths (1..4 layers of 1..1024) of both actor and critic; "tanh" or "relu".
  std::vector<int> hidden = {64, 64};
  std::string activation = "tanh";
  // Adam's epsilon (> 0).
  double adam_epsilon = 1e-5;
  // Threads for the updates, 1 or 2: with 2 the actor's and the critic's gradient passes run in
  // parallel. The model is bit-identical either way.
  int threads = 1;
  // Checkpoint selection, as RL Baselines3 Zoo's EvalCallback: every eval_interval steps
  // (0 = never) the greedy policy plays eval_episodes episodes (1..1000) reset with seeds
  // eval_seed + i, and training returns the best-scoring snapshot (the latest among equals;
  // the final policy is always a candidate). Use seeds disjoint from the final evaluation's.
  int64_t eval_interval = 0;
  int eval_episodes = 20;
  uint64_t eval_seed = 50000;

  // InvalidArgumentError naming the first out-of-range field and its allowed range.
  absl::Status Validate() const;
  bool operator==(const PpoConfig&) const = default;
};

// Stable-Baselines3's PPO defaults where they differ from PpoConfig's (which are CartPole-v1's
// tuned preset): batch 64, 10 epochs, gamma 0.99, GAE lambda 0.95, learning rate 3e-4 and clip
// range 0.2 both constant, entropy 0, value 0.5, max_grad_norm 0.5. The presets of both action
// kinds start from it where the Zoo sets nothing. `env_id` is not checked.
PpoConfig Sb3PpoDefaults(const std::string& env_id);

// The tuned RL Baselines3 Zoo hyperparameters of `env_id` (CartPole-v1, MountainCar-v0,
// Acrobot-v1), exactly, or InvalidArgumentError listing the known ids (also for a
// continuous-action environment: see gaussian_ppo_config.h).
absl::StatusOr<PpoConfig> PpoZooPreset(const std::string& env_id);

// xrl's default: the Zoo preset with the changes that make every seed reach the quality targets
// (measured in bench/RESULTS.md): MountainCar-v0 and Acrobot-v1 take 10 epochs per rollout instead
// of 4 (with 4, updates stay tiny, approx. KL ~3e-4, and the greedy policy stalls at -112..-121 on
// MountainCar and about -74 on Acrobot), and MountainCar-v0 trains on raw rewards (with reward
// normalisation one seed in three stayed near -110 even with 10 epochs) and keeps the best of its
// checkpoints evaluated every 10,000 steps on 50 episodes (seeds 50000+, disjoint from the
// evaluation's 10000+). CartPole-v1 is the Zoo preset unchanged. The continuous-action
// environments' presets, and the change MountainCarContinuous-v0 needs (checkpoint selection),
// are GaussianPpoPreset's (gaussian_ppo_config.h).
absl::StatusOr<PpoConfig> PpoPreset(const std::string& env_id);

nlohmann::json ToJson(const PpoConfig& config);

// Overrides the fields present in `j` (an object with ToJson's keys); an unknown key or a value of
// the wrong type is an InvalidArgumentError naming it, and leaves *config unchanged. Does not
// validate ranges: call Validate().
absl::Status ApplyJson(const nlohmann::json& j, PpoConfig* config);

}  // namespace xrl::rl

#endif  // XRL_CORE_RL_PPO_CONFIG_H_
