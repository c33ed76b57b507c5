// Categorical distribution over discrete actions, parameterised by logits (one column per sample).
#ifndef XRL_CORE_RL_CATEGORICAL_H_
#define XRL_CORE_RL_CATEGORICAL_H_

#include <Eigen/Dense>
#include <span>

#include "core/random/pcg64.h"

namespace xrl::rl {

// Column-wise log-softmax of `logits` (actions x batch), computed stably.
template <typename T>
Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic> LogSoftmax(
    const Eigen::Ref<const Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>>& logits);

// Index of the largest logit; ties go to the lowest index.
int ArgMax(std::span<const float> logits);

// Draws an action with probabilities softmax(logits) using one uniform draw from `rng`.
int SampleFromLogits(std::span<const float> logits, random::Pcg64& rng);

}  // namespace xrl::rl

#endif  // XRL_CORE_RL_CATEGORICAL_H_
