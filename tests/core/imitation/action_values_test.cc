#include "core/imitation/action_values.h"

#include <gtest/gtest.h>

#include <vector>

#include "core/envs/registry.h"
#include "tests/fake_policies.h"

namespace xrl::imitation {
namespace {

// MountainCar-v0 at position 0.46, velocity 0.04: pushing right crosses the flag at 0.5 this
// step (v' = 0.04 + 0.001 - 0.0025 cos(1.38) = 0.04053, x' = 0.50053); not pushing (x' = 0.49953)
// and pushing left (x' = 0.49853) do not.
std::unique_ptr<envs::Env> NearTheFlag() {
  std::unique_ptr<envs::Env> env = *envs::MakeEnv("MountainCar-v0");
  std::vector<float> obs(2);
  const std::vector<double> state = {0.46, 0.04};
  EXPECT_TRUE(env->SetState(state, obs).ok());
  return env;
}

TEST(ActionValuesTest, CriticLookAheadIsRewardPlusDiscountedValueWithoutBootstrapAtTheGoal) {
  const auto env = NearTheFlag();
  const testing::ConstantPolicy critic("MountainCar-v0", 2, 3, 0, /*value=*/-20.0);
  ActionValueOptions options;
  options.gamma = 0.99;
  absl::StatusOr<std::vector<double>> q = ActionValues(*env, critic, options);
  ASSERT_TRUE(q.ok()) << q.status();
  const double not_done = -1.0 + 0.99 * -20.0;
  EXPECT_EQ(*q, (std::vector<double>{not_done, not_done, -1.0}));
  EXPECT_DOUBLE_EQ(ActionGap(*q), 19.8);
  // The environment itself was not stepped.
  EXPECT_EQ(env->GetState(), (std::vector<double>{0.46, 0.04}));
}

TEST(ActionValuesTest, RolloutsFollowTheTeacherAndStopAtTermination) {
  const auto env = NearTheFlag();
  // The teacher always pushes right, so every first action is followed by reaching the flag.
  const testing::ConstantPolicy right("MountainCar-v0", 2, 3, 2);
  ActionValueOptions options;
  options.estimator = QEstimator::kRollout;
  options.gamma = 0.99;
  options.horizon = 5;
  absl::StatusOr<std::vector<double>> q = ActionValues(*env, right, options);
  ASSERT_TRUE(q.ok()) << q.status();
  const double one_more_step = -1.0 + 0.99 * -1.0;
  EXPECT_EQ(*q, (std::vector<double>{one_more_step, one_more_step, -1.0}));
  EXPECT_DOUBLE_EQ(ActionGap(*q), 0.99);

  // With a critic, a rollout that has not terminated by the horizon bootstraps from it.
  std::unique_ptr<envs::Env> start = *envs::MakeEnv("MountainCar-v0");
  std::vector<float> obs(2);
  ASSERT_TRUE(start->SetState(std::vector<double>{-0.5, 0.0}, obs).ok());
  const testing::ConstantPolicy critic("MountainCar-v0", 2, 3, 1, /*value=*/-50.0);
  options.horizon = 2;
  q = ActionValues(*start, critic, options);
  ASSERT_TRUE(q.ok());
  const double expected = -1.0 + 0.99 * -1.0 + 0.99 * 0.99 * -1.0 + 0.99 * 0.99 * 0.99 * -50.0;
  for (double v : *q) EXPECT_DOUBLE_EQ(v, expected);
}

TEST(ActionValuesTest, BadOptionsAndMissingCriticAreErrors) {
  const auto env = NearTheFlag();
  const testing::ConstantPolicy no_critic("MountainCar-v0", 2, 3, 0);
  absl::StatusOr<std::vector<double>> q = ActionValues(*env, no_critic, {});
  EXPECT_EQ(q.status().code(), absl::StatusCode::kFailedPrecondition);
  ActionValueOptions bad;
  bad.gamma = 1.5;
  EXPECT_NE(bad.Validate().message().find("gamma = 1.5 is out of range"), std::string::npos);
  bad = {};
  bad.estimator = QEstimator::kRollout;
  bad.horizon = 0;
  EXPECT_NE(bad.Validate().message().find("horizon = 0"), std::string::npos);
  EXPECT_EQ(ParseQEstimator("oracle").status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(*ParseQEstimator("rollout"), QEstimator::kRollout);
}

TEST(ActionValuesTest, CandidateActionsAreTheTeachersAndAGridOverTheBounds) {
  envs::BoxSpace box;
  box.low = {-1.f};
  box.high = {1.f};
  const std::vector<float> own = {0.3f};
  const std::vector<std::vector<float>> c = CandidateActions(box, own);
  ASSERT_EQ(c.size(), 6u);
  EXPECT_EQ(c[0], own);
  const std::vector<float> grid = {-1.f, -0.5f, 0.f, 0.5f, 1.f};
  for (int g = 0; g < 5; ++g) EXPECT_EQ(c[1 + g], std::vector<float>{grid[g]});
}

}  // namespace
}  // namespace xrl::imitation
