#include "core/eval/evaluate.h"

#include <gtest/gtest.h>

#include <cmath>
#include <span>
#include <string>

#include "core/envs/registry.h"
#include "core/rl/continuous_policy.h"
#include "tests/fake_policies.h"

namespace xrl::eval {
namespace {

using xrl::testing::CartPolePdPolicy;
using xrl::testing::ConstantPolicy;

// +-0.6 along the velocity in MountainCarContinuous-v0, with `action_dim` components (the
// environment has one).
class Pump final : public rl::ContinuousPolicy {
 public:
  explicit Pump(int action_dim, std::string env_id = "MountainCarContinuous-v0")
      : id_(std::move(env_id)), action_dim_(action_dim) {}
  const std::string& env_id() const override { return id_; }
  int obs_dim() const override { return 2; }
  int action_dim() const override { return action_dim_; }
  void Act(std::span<const float> obs, std::span<float> action) const override {
    for (float& a : action) a = obs[1] >= 0.f ? 0.6f : -0.6f;
  }

 private:
  std::string id_;
  int action_dim_;
};

TEST(EvaluateTest, SummariesMatchPerEpisodeReturns) {
  auto result = Evaluate(CartPolePdPolicy(), {10, 1020});
  ASSERT_TRUE(result.ok());
  ASSERT_EQ(result->returns.size(), 10u);
  double mean = 0;
  for (double r : result->returns) mean += r / 10;
  EXPECT_DOUBLE_EQ(result->mean, mean);
  double var = 0;
  for (double r : result->returns) var += (r - mean) * (r - mean) / 10;
  EXPECT_NEAR(result->std, std::sqrt(var), 1e-12);
  EXPECT_EQ(result->reward_threshold, 475.0);
  // The golden episodes 20-22 (seeds 1020-1022) with this controller last the full 500 steps.
  EXPECT_EQ(result->returns[0], 500.0);
  EXPECT_EQ(result->lengths[2], 500);
}

TEST(EvaluateTest, EpisodeIUsesSeedPlusI) {
  auto a = Evaluate(CartPolePdPolicy(), {5, 7});
  auto b = Evaluate(CartPolePdPolicy(), {3, 9});
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->returns[2], b->returns[0]);
  EXPECT_EQ(a->returns[4], b->returns[2]);
}

TEST(EvaluateTest, DoingNothingInMountainCarIsNotSolved) {
  auto result = Evaluate(ConstantPolicy("MountainCar-v0", 2, 3, 1), {3, 0});
  ASSERT_TRUE(result.ok());
  EXPECT_EQ(result->mean, -200.0);
  EXPECT_EQ(result->min, -200.0);
  EXPECT_FALSE(result->solved);
}

TEST(EvaluateTest, BadInputsAreErrors) {
  EXPECT_EQ(Evaluate(CartPolePdPolicy(), {0, 0}).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(Evaluate(ConstantPolicy("MountainCar-v0", 2, 3, 3), {1, 0}).status().code(),
            absl::StatusCode::kInvalidArgument);
  util::CancelToken cancel;
  cancel.Cancel();
  EXPECT_EQ(Evaluate(CartPolePdPolicy(), {5, 0}, &cancel).status().code(),
            absl::StatusCode::kCancelled);
}

// A policy whose shapes do not fit its environment is refused before any step, for either kind.
// (Before the two evaluations were one, the discrete one checked only the observation size: a
// three-action policy for two-action CartPole ran as long as it chose a valid action.)
TEST(EvaluateTest, APolicyOfOtherShapesOrKindIsAnError) {
  EXPECT_EQ(Evaluate(ConstantPolicy("CartPole-v1", 4, 3, 1), {1, 0}).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(Evaluate(ConstantPolicy("Pendulum-v1", 3, 2, 1), {1, 0}).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(Evaluate(Pump(2), {1, 0}).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(Evaluate(Pump(1, "MountainCar-v0"), {1, 0}).status().code(),
            absl::StatusCode::kInvalidArgument);
}

// One evaluation for both kinds: the observer sees each kind's action, and the figures agree
// with the returns it saw.
TEST(EvaluateTest, TheObserverSeesEveryStepOfEitherKind) {
  int discrete_steps = 0;
  const auto d = Evaluate<rl::Discrete>(CartPolePdPolicy(), {2, 1020}, nullptr,
                                        [&](std::span<const float> obs, int action) {
                                          EXPECT_EQ(obs.size(), 4u);
                                          EXPECT_TRUE(action == 0 || action == 1);
                                          ++discrete_steps;
                                        });
  ASSERT_TRUE(d.ok()) << d.status();
  EXPECT_EQ(discrete_steps, d->lengths[0] + d->lengths[1]);
  int box_steps = 0;
  const auto b = Evaluate<rl::Box>(Pump(1), {2, 10000}, nullptr,
                                   [&](std::span<const float> obs, std::span<const float> action) {
                                     ASSERT_EQ(action.size(), 1u);
                                     EXPECT_EQ(std::abs(action[0]), 0.6f);
                                     EXPECT_EQ(action[0] > 0.f, obs[1] >= 0.f);
                                     ++box_steps;
                                   });
  ASSERT_TRUE(b.ok()) << b.status();
  EXPECT_EQ(box_steps, b->lengths[0] + b->lengths[1]);
  // MountainCarContinuous-v0 rewards -0.1 a^2 per step and 100 at the goal (its threshold: 90).
  EXPECT_TRUE(b->solved);
  EXPECT_NEAR(b->returns[0], 100.0 - 0.1 * 0.36 * b->lengths[0], 1e-3);
}

}  // namespace
}  // namespace xrl::eval
