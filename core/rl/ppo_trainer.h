// Trains a PPO teacher (Stable-Baselines3's algorithm) on a vector of environments.
#ifndef XRL_CORE_RL_PPO_TRAINER_H_
#define XRL_CORE_RL_PPO_TRAINER_H_

#include <cstdint>
#include <functional>
#include <vector>

#include "absl/status/statusor.h"
#include "core/rl/ppo_config.h"
#include "core/rl/ppo_run.h"
#include "core/rl/ppo_teacher.h"
#include "core/rl/train_checkpoint.h"
#include "core/rl/train_progress.h"
#include "core/util/cancel_token.h"

namespace xrl::rl {

// The final policy (or the best evaluated one when eval_interval > 0), the curve, the
// evaluations and how checkpoints were used.
using TrainResult = PpoRunResult<PpoTeacher>;

// Trains until at least config.total_timesteps steps (whole rollouts of num_envs * n_steps).
// `on_progress` (may be null) runs on the calling thread after each iteration. `cancel` (may be
// null) is checked before every rollout step and every minibatch of the update, so a cancel takes
// effect within one vector step or one minibatch; once set, returns CancelledError. Same config and
// seed on the same machine give a bit-identical teacher, also when the run is interrupted and
// resumed from any of its checkpoints (`checkpointing`, may be null: none saved or resumed).
absl::StatusOr<TrainResult> TrainPpo(
    const PpoConfig& config, const std::function<void(const TrainProgress&)>& on_progress = nullptr,
    const util::CancelToken* cancel = nullptr, const TrainCheckpointing* checkpointing = nullptr);

}  // namespace xrl::rl

#endif  // XRL_CORE_RL_PPO_TRAINER_H_
