#include "core/rl/gaussian.h"

#include <cassert>
#include <cmath>

namespace xrl::rl {
namespace {

constexpr double kHalfLog2Pi = 0.91893853320467274178;  // log(2 pi) / 2
constexpr double kTwoPi = 6.283185307179586;

}  // namespace

double GaussianLogProb(std::span<const float> mean, std::span<const float> log_sigma,
                       std::span<const float> action) {
  assert(mean.size() == log_sigma.size() && mean.size() == action.size());
  double total = 0.0;
  for (size_t k = 0; k < mean.size(); ++k) {
    const double z = (static_cast<double>(action[k]) - mean[k]) * std::exp(-log_sigma[k]);
    total += -0.5 * z * z - log_sigma[k] - kHalfLog2Pi;
  }
  return total;
}

double GaussianEntropy(std::span<const float> log_sigma) {
  double total = 0.0;
  for (float s : log_sigma) total += 0.5 + kHalfLog2Pi + s;
  return total;
}

double StandardNormal(random::Pcg64& rng) {
  // 1 - u lies in (0, 1], so the logarithm is finite.
  const double u1 = 1.0 - rng.NextDouble();
  const double u2 = rng.NextDouble();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(kTwoPi * u2);
}

Eigen::MatrixXf SdeLogSigma(const Eigen::Ref<const Eigen::MatrixXf>& latent,
                            const Eigen::Ref<const Eigen::MatrixXf>& log_std) {
  const Eigen::MatrixXf var_w = (2.0f * log_std.array()).exp().matrix();  // latent x action
  const Eigen::MatrixXf variance = (var_w.transpose() * latent.array().square().matrix()).array() +
                                   static_cast<float>(kSdeEpsilon);  // action x n
  return (0.5f * variance.array().log()).matrix();
}

Eigen::MatrixXf SdeLogStdGradient(const Eigen::Ref<const Eigen::MatrixXf>& latent,
                                  const Eigen::Ref<const Eigen::MatrixXf>& log_std,
                                  const Eigen::Ref<const Eigen::MatrixXf>& log_sigma,
                                  const Eigen::Ref<const Eigen::MatrixXf>& d_log_sigma) {
  // d log sigma_ik / d log_std_jk = latent_ij^2 std_jk^2 / sigma_ik^2.
  const Eigen::MatrixXf scaled =
      (d_log_sigma.array() * (-2.0f * log_sigma.array()).exp()).matrix();  // action x n
  const Eigen::MatrixXf var_w = (2.0f * log_std.array()).exp().matrix();   // latent x action
  const Eigen::MatrixXf grad = latent.array().square().matrix() * scaled.transpose();
  return (grad.array() * var_w.array()).matrix();
}

}  // namespace xrl::rl
