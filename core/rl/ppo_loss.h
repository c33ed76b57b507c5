// PPO's clipped surrogate objective, value loss and entropy bonus with their analytic gradients
// with respect to the policy logits and the value predictions (Stable-Baselines3's definition):
//   loss = -mean(min(A r, A clip(r, 1-eps, 1+eps))) + vf_coef mean((R - V)^2) - ent_coef mean(H)
// with r = exp(logp - logp_old).
#ifndef XRL_CORE_RL_PPO_LOSS_H_
#define XRL_CORE_RL_PPO_LOSS_H_

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <span>

namespace xrl::rl {

struct PpoLossCoefficients {
  double clip_range = 0.2;
  double vf_coef = 0.5;
  double ent_coef = 0.0;
};

// The clipped surrogate's per-sample part, the same for every policy distribution: the sums over
// a mini-batch of n samples and each sample's gradient with respect to its new log-probability.
struct ClippedSurrogate {
  double policy_sum = 0.0;  // of min(A r, A clip(r, 1-eps, 1+eps))
  double kl_sum = 0.0;      // of (r - 1) - log r
  int clipped = 0;          // samples with |r - 1| > eps

  // Adds one sample (log r = logp - logp_old, advantage `adv`); returns dLoss/dlogp for the
  // loss -mean(min(...)), inv_n = 1/n. The unclipped branch carries the gradient when it is the
  // minimum (at a tie the ratio lies inside the clip range, where both branches agree).
  double Add(double log_ratio, double adv, double clip_range, double inv_n) {
    const double ratio = std::exp(log_ratio);
    const double clipped_ratio = std::clamp(ratio, 1.0 - clip_range, 1.0 + clip_range);
    const double unclipped_term = adv * ratio;
    const double clipped_term = adv * clipped_ratio;
    policy_sum += std::min(unclipped_term, clipped_term);
    if (std::abs(ratio - 1.0) > clip_range) ++clipped;
    kl_sum += (ratio - 1.0) - log_ratio;
    return unclipped_term <= clipped_term ? -adv * ratio * inv_n : 0.0;
  }

  // The means: policy loss (-mean of the minimum), SB3's approximate KL, the clipped fraction.
  template <typename Result>
  void Finish(double inv_n, Result* out) const {
    out->policy_loss = -policy_sum * inv_n;
    out->approx_kl = kl_sum * inv_n;
    out->clip_fraction = clipped * inv_n;
  }
};

template <typename T>
struct PpoLossResult {
  using Matrix = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>;
  double total = 0.0;
  double policy_loss = 0.0;
  double value_loss = 0.0;  // mean squared error, before vf_coef
  double entropy = 0.0;     // mean entropy of the new policy
  double approx_kl = 0.0;   // mean((r - 1) - log r), SB3's estimator
  double clip_fraction = 0.0;
  Matrix d_logits;  // dTotal/dLogits, actions x n
  Matrix d_values;  // dTotal/dValues, 1 x n
};

// The policy part (clipped surrogate and entropy bonus; fills d_logits and the policy statistics)
// and the value part (fills d_values and value_loss) depend on disjoint inputs, so the actor's
// and the critic's updates can run in parallel. PpoLoss is their sum.
template <typename T>
void PolicyLoss(const Eigen::Ref<const Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>>& logits,
                std::span<const int> actions, std::span<const T> old_log_probs,
                std::span<const T> advantages, const PpoLossCoefficients& coef,
                PpoLossResult<T>* out);
template <typename T>
void ValueLoss(const Eigen::Ref<const Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>>& values,
               std::span<const T> returns, const PpoLossCoefficients& coef, PpoLossResult<T>* out);

// logits: actions x n; values: 1 x n; the spans have n entries. `advantages` are used as given
// (normalise them before the call if wanted).
template <typename T>
PpoLossResult<T> PpoLoss(
    const Eigen::Ref<const Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>>& logits,
    const Eigen::Ref<const Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>>& values,
    std::span<const int> actions, std::span<const T> old_log_probs, std::span<const T> advantages,
    std::span<const T> returns, const PpoLossCoefficients& coef);

}  // namespace xrl::rl

#endif  // XRL_CORE_RL_PPO_LOSS_H_
