// What PPO training reports as it goes, shared by the discrete and the Gaussian trainer.
#ifndef XRL_CORE_RL_TRAIN_PROGRESS_H_
#define XRL_CORE_RL_TRAIN_PROGRESS_H_

#include <cstdint>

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

}  // namespace xrl::rl

#endif  // XRL_CORE_RL_TRAIN_PROGRESS_H_
