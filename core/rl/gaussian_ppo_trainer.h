// Trains a PPO teacher with a Gaussian policy (Stable-Baselines3's PPO on a Box action space) on
// a vector of continuous-action environments.
#ifndef XRL_CORE_RL_GAUSSIAN_PPO_TRAINER_H_
#define XRL_CORE_RL_GAUSSIAN_PPO_TRAINER_H_

#include <cstdint>
#include <functional>
#include <vector>

#include "absl/status/statusor.h"
#include "core/rl/gaussian_ppo_config.h"
#include "core/rl/gaussian_ppo_teacher.h"
#include "core/rl/ppo_run.h"
#include "core/util/cancel_token.h"

namespace xrl::rl {

// As TrainResult; the curve's entropy is the Gaussian's.
using GaussianTrainResult = PpoRunResult<GaussianPpoTeacher>;

// SB3's conventions: actions are sampled from N(mean, sigma) and stored unclipped (their
// log-probability is the unclipped sample's), clipped to the action box only when stepping; the
// greedy policy is the clipped mean. Everything else (GAE with terminated/truncated kept apart,
// VecNormalize, Adam, global gradient clipping over actor, log-std and critic, checkpoint
// selection, schedules) is TrainPpo's. config.ppo.threads is accepted but the update runs on the
// calling thread. Same config and seed on the same machine give a bit-identical teacher, also
// when resumed from any of its checkpoints (as TrainPpo's); `cancel` is checked as TrainPpo does.
absl::StatusOr<GaussianTrainResult> TrainGaussianPpo(
    const GaussianPpoConfig& config,
    const std::function<void(const TrainProgress&)>& on_progress = nullptr,
    const util::CancelToken* cancel = nullptr, const TrainCheckpointing* checkpointing = nullptr);

}  // namespace xrl::rl

#endif  // XRL_CORE_RL_GAUSSIAN_PPO_TRAINER_H_
