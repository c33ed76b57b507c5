// Trains a PPO teacher (Stable-Baselines3's algorithm) on a vector of environments.
#ifndef XRL_CORE_RL_PPO_TRAINER_H_
#define XRL_CORE_RL_PPO_TRAINER_H_

#include <cstdint>
#include <functional>
#include <vector>

#include "absl/status/statusor.h"
#include "core/rl/ppo_config.h"
#include "core/rl/ppo_teacher.h"
#include "core/util/cancel_token.h"

namespace xrl::rl {

// Reported after every rollout-and-update iteration.
struct TrainProgress {
  int iteration = 0;
  int64_t timesteps = 0;        // environment steps so far, all environments
  int64_t total_timesteps = 0;  // steps training will take (whole rollouts)
  int episodes = 0;             // completed episodes so far
  double mean_return = 0.0;     // undiscounted raw return, mean of the last 100 episodes
  double mean_length = 0.0;     // of the same episodes
  double policy_loss = 0.0;     // means over the iteration's mini-batches
  double value_loss = 0.0;
  double entropy = 0.0;
  double approx_kl = 0.0;
  double clip_fraction = 0.0;
  double learning_rate = 0.0;
  double clip_range = 0.0;
  double steps_per_second = 0.0;  // since training started, wall clock
};

// One checkpoint evaluation (config.eval_interval > 0).
struct CheckpointEval {
  int64_t timesteps = 0;
  double mean_return = 0.0;  // greedy policy, config.eval_episodes episodes
};

struct TrainResult {
  // The final policy, or the best checkpoint when eval_interval > 0.
  PpoTeacher teacher;
  std::vector<TrainProgress> curve;  // one entry per iteration
  std::vector<CheckpointEval> checkpoints;
  int64_t selected_timesteps = 0;  // when the returned teacher was taken
  double wall_seconds = 0.0;
};

// Trains until at least config.total_timesteps steps (whole rollouts of num_envs * n_steps).
// `on_progress` (may be null) runs on the calling thread after each iteration. `cancel` (may be
// null) is checked before every rollout; once set, returns CancelledError. Same config and seed
// on the same machine give a bit-identical teacher.
absl::StatusOr<TrainResult> TrainPpo(
    const PpoConfig& config, const std::function<void(const TrainProgress&)>& on_progress = nullptr,
    const util::CancelToken* cancel = nullptr);

}  // namespace xrl::rl

#endif  // XRL_CORE_RL_PPO_TRAINER_H_
