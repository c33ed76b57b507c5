#include "core/rl/ppo_loss.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/random/pcg64.h"
#include "core/rl/categorical.h"

namespace xrl::rl {
namespace {

struct Batch {
  Eigen::MatrixXd logits, values;
  std::vector<int> actions;
  std::vector<double> old_log_probs, advantages, returns;
};

// Old log-probabilities are perturbed so that some ratios fall outside the clip range.
Batch MakeBatch() {
  random::Pcg64 rng(4);
  Batch b;
  const int n = 12, a = 3;
  b.logits.resize(a, n);
  b.values.resize(1, n);
  for (int i = 0; i < b.logits.size(); ++i) b.logits.data()[i] = rng.NextDouble() * 2 - 1;
  const Eigen::MatrixXd log_p = LogSoftmax<double>(b.logits);
  for (int i = 0; i < n; ++i) {
    b.actions.push_back(static_cast<int>(rng.NextUint64() % a));
    b.old_log_probs.push_back(log_p(b.actions[i], i) + (rng.NextDouble() - 0.5) * 0.8);
    b.advantages.push_back(rng.NextDouble() * 2 - 1);
    b.returns.push_back(rng.NextDouble() * 4 - 2);
    b.values(0, i) = rng.NextDouble() * 4 - 2;
  }
  return b;
}

double Total(const Batch& b, const PpoLossCoefficients& c) {
  return PpoLoss<double>(b.logits, b.values, b.actions, b.old_log_probs, b.advantages, b.returns, c)
      .total;
}

TEST(PpoLossTest, GradientsMatchFiniteDifferences) {
  Batch b = MakeBatch();
  const PpoLossCoefficients coef{0.2, 0.5, 0.01};
  const PpoLossResult<double> r = PpoLoss<double>(b.logits, b.values, b.actions, b.old_log_probs,
                                                  b.advantages, b.returns, coef);
  ASSERT_GT(r.clip_fraction, 0.0);  // the check covers clipped samples
  ASSERT_LT(r.clip_fraction, 1.0);
  const double h = 1e-6;
  for (int i = 0; i < b.logits.size(); ++i) {
    const double saved = b.logits.data()[i];
    b.logits.data()[i] = saved + h;
    const double up = Total(b, coef);
    b.logits.data()[i] = saved - h;
    const double down = Total(b, coef);
    b.logits.data()[i] = saved;
    EXPECT_NEAR(r.d_logits.data()[i], (up - down) / (2 * h), 1e-7) << "logit " << i;
  }
  for (int i = 0; i < b.values.size(); ++i) {
    const double saved = b.values.data()[i];
    b.values.data()[i] = saved + h;
    const double up = Total(b, coef);
    b.values.data()[i] = saved - h;
    const double down = Total(b, coef);
    b.values.data()[i] = saved;
    EXPECT_NEAR(r.d_values.data()[i], (up - down) / (2 * h), 1e-7) << "value " << i;
  }
}

TEST(PpoLossTest, AtRatioOneTheLossIsMinusMeanAdvantage) {
  Batch b = MakeBatch();
  const Eigen::MatrixXd log_p = LogSoftmax<double>(b.logits);
  double mean_adv = 0;
  for (size_t i = 0; i < b.actions.size(); ++i) {
    b.old_log_probs[i] = log_p(b.actions[i], i);
    mean_adv += b.advantages[i] / b.actions.size();
  }
  const auto r =
      PpoLoss<double>(b.logits, b.values, b.actions, b.old_log_probs, b.advantages, b.returns, {});
  EXPECT_NEAR(r.policy_loss, -mean_adv, 1e-12);
  EXPECT_NEAR(r.approx_kl, 0.0, 1e-12);
  EXPECT_EQ(r.clip_fraction, 0.0);
}

TEST(PpoLossTest, UniformLogitsHaveMaximalEntropy) {
  Eigen::MatrixXd logits = Eigen::MatrixXd::Zero(3, 1), values = Eigen::MatrixXd::Zero(1, 1);
  const std::vector<int> actions = {0};
  const std::vector<double> old = {std::log(1.0 / 3)}, adv = {0.0}, ret = {0.0};
  const auto r = PpoLoss<double>(logits, values, actions, old, adv, ret, {});
  EXPECT_NEAR(r.entropy, std::log(3.0), 1e-12);
}

TEST(CategoricalTest, SamplingFollowsTheProbabilities) {
  random::Pcg64 rng(8);
  const std::vector<float> logits = {0.0f, std::log(3.0f)};  // p = 0.25, 0.75
  int ones = 0;
  for (int i = 0; i < 20000; ++i) ones += SampleFromLogits(logits, rng);
  EXPECT_NEAR(ones / 20000.0, 0.75, 0.015);
  EXPECT_EQ(ArgMax(logits), 1);
  EXPECT_EQ(ArgMax(std::vector<float>{1.0f, 1.0f}), 0);  // ties to the lowest index
}

}  // namespace
}  // namespace xrl::rl
