// The epochs of shuffled mini-batches a PPO update makes over one rollout, for either action kind:
// what each mini-batch holds, and the loop that fills it and averages the losses.
#ifndef XRL_CORE_RL_MINIBATCHES_H_
#define XRL_CORE_RL_MINIBATCHES_H_

#include <Eigen/Dense>
#include <functional>
#include <vector>

#include "core/random/pcg64.h"
#include "core/rl/gae.h"
#include "core/rl/ppo_config.h"
#include "core/rl/rollout_buffer.h"
#include "core/rl/train_progress.h"
#include "core/util/cancel_token.h"

namespace xrl::rl {

// One mini-batch of b samples, gathered from the rollout (the trainer gathers its actions itself,
// by `indices`).
struct Minibatch {
  Eigen::MatrixXf obs;       // obs_dim x b
  std::vector<int> indices;  // positions in the rollout, [t * num_envs + e]
  std::vector<float> old_log_probs;
  std::vector<float> advantages;  // normalised (mean 0, unbiased std 1) when the config says so
  std::vector<float> returns;     // the value targets
  int size() const { return static_cast<int>(indices.size()); }
};

// What one mini-batch's update reports; averaged into TrainProgress.
struct MinibatchLosses {
  double policy_loss = 0.0;
  double value_loss = 0.0;
  double entropy = 0.0;
  double approx_kl = 0.0;
  double clip_fraction = 0.0;
};

// config.n_epochs passes over the rollout, each in a new order (Fisher-Yates with `rng`, carried
// over from the previous pass) cut into mini-batches of config.batch_size (the last one shorter);
// `update` takes each one. Writes the mean losses into *progress. False, as soon as `cancel` (may
// be null) is set, checked before every mini-batch.
bool ForEachMinibatch(const RolloutBuffer& rollout, const GaeOutputs& gae, const PpoConfig& config,
                      random::Pcg64& rng, const util::CancelToken* cancel,
                      const std::function<MinibatchLosses(const Minibatch&)>& update,
                      TrainProgress* progress);

}  // namespace xrl::rl

#endif  // XRL_CORE_RL_MINIBATCHES_H_
