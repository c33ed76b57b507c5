#include "core/rl/gaussian_ppo_loss.h"

#include <algorithm>
#include <cassert>
#include <cmath>

#include "core/rl/gaussian.h"

namespace xrl::rl {

GaussianPolicyLossResult GaussianPolicyLoss(const Eigen::Ref<const Eigen::MatrixXf>& mean,
                                            const Eigen::Ref<const Eigen::MatrixXf>& log_sigma,
                                            const Eigen::Ref<const Eigen::MatrixXf>& actions,
                                            std::span<const float> old_log_probs,
                                            std::span<const float> advantages,
                                            const PpoLossCoefficients& coef) {
  const int n = static_cast<int>(mean.cols());
  const int dim = static_cast<int>(mean.rows());
  assert(log_sigma.rows() == dim && log_sigma.cols() == n && actions.cols() == n);
  GaussianPolicyLossResult out;
  out.d_mean = Eigen::MatrixXf::Zero(dim, n);
  out.d_log_sigma = Eigen::MatrixXf::Zero(dim, n);
  const double inv_n = 1.0 / n;
  ClippedSurrogate surrogate;
  double entropy_sum = 0;
  for (int i = 0; i < n; ++i) {
    const std::span<const float> mu(mean.col(i).data(), dim);
    const std::span<const float> ls(log_sigma.col(i).data(), dim);
    const std::span<const float> a(actions.col(i).data(), dim);
    const double log_ratio = GaussianLogProb(mu, ls, a) - old_log_probs[i];
    const double d_logp = surrogate.Add(log_ratio, advantages[i], coef.clip_range, inv_n);
    entropy_sum += GaussianEntropy(ls);
    for (int k = 0; k < dim; ++k) {
      const double inv_sigma = std::exp(-static_cast<double>(ls[k]));
      const double z = (static_cast<double>(a[k]) - mu[k]) * inv_sigma;
      // dlogp/dmu = z / sigma; dlogp/dlog sigma = z^2 - 1; dH/dlog sigma = 1.
      out.d_mean(k, i) = static_cast<float>(d_logp * z * inv_sigma);
      out.d_log_sigma(k, i) = static_cast<float>(d_logp * (z * z - 1.0) - coef.ent_coef * inv_n);
    }
  }
  surrogate.Finish(inv_n, &out);
  out.entropy = entropy_sum * inv_n;
  return out;
}

}  // namespace xrl::rl
