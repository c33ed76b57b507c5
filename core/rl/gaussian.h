// Gaussian action distributions for continuous control (Stable-Baselines3's
// DiagGaussianDistribution and StateDependentNoiseDistribution), written per sample: a mean and a
// log standard deviation for every action component of every sample (columns). The PPO loss works
// on these; the two parameterisations differ only in how log sigma comes from their parameters.
#ifndef XRL_CORE_RL_GAUSSIAN_H_
#define XRL_CORE_RL_GAUSSIAN_H_

#include <Eigen/Dense>
#include <span>

#include "core/random/pcg64.h"

namespace xrl::rl {

// log N(a; mean, sigma) summed over the components (no squashing, SB3's convention):
// sum_k -(a_k - mean_k)^2 / (2 sigma_k^2) - log sigma_k - log(2 pi) / 2.
double GaussianLogProb(std::span<const float> mean, std::span<const float> log_sigma,
                       std::span<const float> action);

// Differential entropy summed over the components: sum_k 1/2 + log(2 pi) / 2 + log sigma_k.
double GaussianEntropy(std::span<const float> log_sigma);

// One standard-normal draw (Box-Muller on two uniform draws of `rng`, the cosine branch).
double StandardNormal(random::Pcg64& rng);

// gSDE's per-sample log sigma (SB3's StateDependentNoiseDistribution with full_std, no expln):
// sigma_k^2 = sum_j latent_j^2 exp(log_std_jk)^2 + 1e-6, for `latent` (latent_dim x n, the
// policy's last hidden features, treated as constants) and `log_std` (latent_dim x action_dim).
// Returns action_dim x n.
Eigen::MatrixXf SdeLogSigma(const Eigen::Ref<const Eigen::MatrixXf>& latent,
                            const Eigen::Ref<const Eigen::MatrixXf>& log_std);

// Chains dLoss/dlog sigma (action_dim x n) through SdeLogSigma to dLoss/dlog_std
// (latent_dim x action_dim): sum_i dL/dlog sigma_ik * latent_ij^2 std_jk^2 / sigma_ik^2.
Eigen::MatrixXf SdeLogStdGradient(const Eigen::Ref<const Eigen::MatrixXf>& latent,
                                  const Eigen::Ref<const Eigen::MatrixXf>& log_std,
                                  const Eigen::Ref<const Eigen::MatrixXf>& log_sigma,
                                  const Eigen::Ref<const Eigen::MatrixXf>& d_log_sigma);

// SB3's gSDE variance floor.
inline constexpr double kSdeEpsilon = 1e-6;

}  // namespace xrl::rl

#endif  // XRL_CORE_RL_GAUSSIAN_H_
