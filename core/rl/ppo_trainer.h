// Trains a PPO teacher (Stable-Baselines3's algorithm) on a vector of environments.
#ifndef XRL_CORE_RL_PPO_TRAINER_H_
#define XRL_CORE_RL_PPO_TRAINER_H_

#include <cstdint>
#include <functional>
#include <vector>

#include "absl/status/statusor.h"
#include "core/rl/ppo_config.h"
#include "core/rl/ppo_teacher.h"
#include "core/rl/train_checkpoint.h"
#include "core/rl/train_progress.h"
#include "core/util/cancel_token.h"

namespace xrl::rl {

struct TrainResult {
  // The final policy, or the best checkpoint when eval_interval > 0.
  PpoTeacher teacher;
  std::vector<TrainProgress> curve;  // one entry per iteration
  std::vector<CheckpointEval> checkpoints;
  int64_t selected_timesteps = 0;  // when the returned teacher was taken
  double wall_seconds = 0.0;       // of this run and, when resumed, the runs before it
  ResumeInfo resume;
};

// Trains until at least config.total_timesteps steps (whole rollouts of num_envs * n_steps).
// `on_progress` (may be null) runs on the calling thread after each iteration. `cancel` (may be
// null) is checked before every rollout; once set, returns CancelledError. Same config and seed
// on the same machine give a bit-identical teacher, also when the run is interrupted and resumed
// from any of its checkpoints (`checkpointing`, may be null: none saved or resumed).
absl::StatusOr<TrainResult> TrainPpo(
    const PpoConfig& config, const std::function<void(const TrainProgress&)>& on_progress = nullptr,
    const util::CancelToken* cancel = nullptr, const TrainCheckpointing* checkpointing = nullptr);

}  // namespace xrl::rl

#endif  // XRL_CORE_RL_PPO_TRAINER_H_
