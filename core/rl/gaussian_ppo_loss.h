// PPO's clipped surrogate objective and entropy bonus for a Gaussian policy, with analytic
// gradients with respect to the per-sample means and log standard deviations (SB3's definition):
//   loss = -mean(min(A r, A clip(r, 1-eps, 1+eps))) - ent_coef mean(H),  r = exp(logp - logp_old)
// The value part is ValueLoss (ppo_loss.h), unchanged.
#ifndef XRL_CORE_RL_GAUSSIAN_PPO_LOSS_H_
#define XRL_CORE_RL_GAUSSIAN_PPO_LOSS_H_

#include <Eigen/Dense>
#include <span>

#include "core/rl/ppo_loss.h"

namespace xrl::rl {

struct GaussianPolicyLossResult {
  double policy_loss = 0.0;
  double entropy = 0.0;    // mean entropy of the new policy
  double approx_kl = 0.0;  // mean((r - 1) - log r), SB3's estimator
  double clip_fraction = 0.0;
  Eigen::MatrixXf d_mean;       // dLoss/dmean, action_dim x n
  Eigen::MatrixXf d_log_sigma;  // dLoss/dlog sigma, action_dim x n
};

// mean, log_sigma, actions: action_dim x n (actions as sampled, unclipped); the spans have n
// entries. `advantages` are used as given. Uses coef.clip_range and coef.ent_coef.
GaussianPolicyLossResult GaussianPolicyLoss(const Eigen::Ref<const Eigen::MatrixXf>& mean,
                                            const Eigen::Ref<const Eigen::MatrixXf>& log_sigma,
                                            const Eigen::Ref<const Eigen::MatrixXf>& actions,
                                            std::span<const float> old_log_probs,
                                            std::span<const float> advantages,
                                            const PpoLossCoefficients& coef);

}  // namespace xrl::rl

#endif  // XRL_CORE_RL_GAUSSIAN_PPO_LOSS_H_
