// Gaussian policy pieces: analytic log-probabilities and entropies, gradients against finite
// differences, the normal sampler's moments, the gSDE variance and its chain rule.
#include "core/rl/gaussian.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/rl/gaussian_ppo_loss.h"

namespace xrl::rl {
namespace {

constexpr double kPi = 3.141592653589793;

TEST(GaussianTest, LogProbOfTheMeanOfAStandardNormal) {
  const std::vector<float> zero = {0.f};
  EXPECT_NEAR(GaussianLogProb(zero, zero, zero), -0.5 * std::log(2 * kPi), 1e-12);
}

TEST(GaussianTest, LogProbMatchesTheDensityFormula) {
  // Two components: N(1, 0.5^2) at 2 and N(-1, 2^2) at 0.
  const std::vector<float> mean = {1.f, -1.f};
  const std::vector<float> log_sigma = {std::log(0.5f), std::log(2.f)};
  const std::vector<float> a = {2.f, 0.f};
  const double want = std::log(1 / (0.5 * std::sqrt(2 * kPi)) * std::exp(-0.5 * 4.0)) +
                      std::log(1 / (2.0 * std::sqrt(2 * kPi)) * std::exp(-0.5 * 0.25));
  EXPECT_NEAR(GaussianLogProb(mean, log_sigma, a), want, 1e-6);
}

TEST(GaussianTest, EntropyIsHalfLogTwoPiESigmaSquared) {
  const std::vector<float> log_sigma = {0.f, std::log(3.f)};
  const double want =
      0.5 * std::log(2 * kPi * std::exp(1.0)) + 0.5 * std::log(2 * kPi * std::exp(1.0) * 9.0);
  EXPECT_NEAR(GaussianEntropy(log_sigma), want, 1e-6);
}

TEST(GaussianTest, StandardNormalHasMeanZeroAndVarianceOne) {
  random::Pcg64 rng(3);
  constexpr int kN = 200000;
  double sum = 0, sq = 0, fourth = 0;
  for (int i = 0; i < kN; ++i) {
    const double z = StandardNormal(rng);
    sum += z;
    sq += z * z;
    fourth += z * z * z * z;
  }
  // Standard errors: 1/sqrt(N) = 0.0022 for the mean, sqrt(2/N) = 0.0032 for the variance; the
  // margins are about 5 of them. The fourth moment (3) rules out a uniform in disguise.
  EXPECT_NEAR(sum / kN, 0.0, 0.011);
  EXPECT_NEAR(sq / kN, 1.0, 0.016);
  EXPECT_NEAR(fourth / kN, 3.0, 0.08);
}

// The loss as a function of (mean, log sigma), in double, for finite differences.
double LossAt(const Eigen::MatrixXf& mean, const Eigen::MatrixXf& log_sigma,
              const Eigen::MatrixXf& actions, const std::vector<float>& old_lp,
              const std::vector<float>& adv, const PpoLossCoefficients& coef) {
  const GaussianPolicyLossResult r =
      GaussianPolicyLoss(mean, log_sigma, actions, old_lp, adv, coef);
  return r.policy_loss - coef.ent_coef * r.entropy;
}

TEST(GaussianPpoLossTest, GradientsMatchFiniteDifferences) {
  Eigen::MatrixXf mean(2, 3), log_sigma(2, 3), actions(2, 3);
  mean << 0.1f, -0.3f, 0.5f, 0.2f, 0.0f, -0.4f;
  log_sigma << -0.2f, 0.1f, -0.5f, 0.3f, 0.0f, -0.1f;
  actions << 0.3f, -0.1f, 0.2f, -0.2f, 0.4f, -0.6f;
  // Old log-probs near the new ones, so some ratios fall inside the clip range and one outside.
  std::vector<float> old_lp(3);
  for (int i = 0; i < 3; ++i) {
    old_lp[i] = static_cast<float>(GaussianLogProb(
        {mean.col(i).data(), 2}, {log_sigma.col(i).data(), 2}, {actions.col(i).data(), 2}));
  }
  old_lp[2] -= 0.5f;  // ratio e^0.5 > 1.2: clipped for a positive advantage
  const std::vector<float> adv = {1.0f, -0.7f, 0.9f};
  const PpoLossCoefficients coef{0.2, 0.5, 0.01};
  const GaussianPolicyLossResult r =
      GaussianPolicyLoss(mean, log_sigma, actions, old_lp, adv, coef);
  EXPECT_EQ(r.clip_fraction, 1.0 / 3.0);
  constexpr float kH = 1e-3f;
  for (int i = 0; i < 3; ++i) {
    for (int k = 0; k < 2; ++k) {
      Eigen::MatrixXf up = mean, down = mean;
      up(k, i) += kH;
      down(k, i) -= kH;
      const double fd_mean = (LossAt(up, log_sigma, actions, old_lp, adv, coef) -
                              LossAt(down, log_sigma, actions, old_lp, adv, coef)) /
                             (2 * kH);
      EXPECT_NEAR(r.d_mean(k, i), fd_mean, 2e-3) << k << "," << i;
      Eigen::MatrixXf s_up = log_sigma, s_down = log_sigma;
      s_up(k, i) += kH;
      s_down(k, i) -= kH;
      const double fd_sigma = (LossAt(mean, s_up, actions, old_lp, adv, coef) -
                               LossAt(mean, s_down, actions, old_lp, adv, coef)) /
                              (2 * kH);
      EXPECT_NEAR(r.d_log_sigma(k, i), fd_sigma, 2e-3) << k << "," << i;
    }
  }
  // The clipped sample carries no surrogate gradient, only the entropy bonus's.
  EXPECT_EQ(r.d_mean(0, 2), 0.f);
  EXPECT_FLOAT_EQ(r.d_log_sigma(0, 2), static_cast<float>(-coef.ent_coef / 3));
}

TEST(GaussianSdeTest, VarianceIsLatentSquaresTimesWeightVariances) {
  Eigen::MatrixXf latent(2, 1), log_std(2, 1);
  latent << 0.5f, -2.0f;
  log_std << std::log(2.f), std::log(0.5f);
  // 0.25 * 4 + 4 * 0.25 + 1e-6 = 2 + 1e-6.
  const Eigen::MatrixXf ls = SdeLogSigma(latent, log_std);
  EXPECT_NEAR(ls(0, 0), 0.5 * std::log(2.0 + 1e-6), 1e-6);
}

TEST(GaussianSdeTest, LogStdGradientMatchesFiniteDifferences) {
  Eigen::MatrixXf latent(3, 2), log_std(3, 2), d_log_sigma(2, 2);
  latent << 0.3f, -0.5f, 0.9f, 0.1f, -0.2f, 0.7f;
  log_std << -0.3f, 0.2f, 0.1f, -0.4f, 0.0f, 0.5f;
  d_log_sigma << 0.7f, -0.2f, 0.4f, 1.1f;
  // L = sum(d_log_sigma .* log_sigma(log_std)): its gradient is the chain rule under test.
  const auto loss = [&](const Eigen::MatrixXf& s) {
    return static_cast<double>((d_log_sigma.array() * SdeLogSigma(latent, s).array()).sum());
  };
  const Eigen::MatrixXf g =
      SdeLogStdGradient(latent, log_std, SdeLogSigma(latent, log_std), d_log_sigma);
  constexpr float kH = 1e-3f;
  for (int j = 0; j < 3; ++j) {
    for (int k = 0; k < 2; ++k) {
      Eigen::MatrixXf up = log_std, down = log_std;
      up(j, k) += kH;
      down(j, k) -= kH;
      EXPECT_NEAR(g(j, k), (loss(up) - loss(down)) / (2 * kH), 1e-3) << j << "," << k;
    }
  }
}

}  // namespace
}  // namespace xrl::rl
