// Policy maps: grid values, split lines (exact for the MountainCars, leaf boundaries for
// Pendulum-v1), trajectories, refusals, and the gnuplot script drawn from a map.
#include "core/report/policy_map.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/envs/registry.h"
#include "core/report/charts.h"
#include "core/students/tree.h"

namespace xrl::report {
namespace {

using ::testing::HasSubstr;

students::TreeNode Split(int feature, double threshold, int left, int right, double value) {
  students::TreeNode n;
  n.feature = feature;
  n.threshold = threshold;
  n.left = left;
  n.right = right;
  n.samples = 10;
  n.weighted_samples = 10;
  n.value = {value};
  return n;
}

students::TreeNode Leaf(double value) { return Split(-1, 0.0, -1, -1, value); }

// A continuous-action regression tree over `env_id`'s action box.
students::RegressionTree Tree(const std::string& env_id, std::vector<students::TreeNode> nodes) {
  const envs::EnvSpec& spec = **envs::FindEnv(env_id);
  return students::RegressionTree(env_id, spec.obs_dim(), spec.action_box.low, spec.action_box.high,
                                  std::move(nodes));
}

MapAgent AgentOf(const std::string& name, const students::RegressionTree& tree) {
  return {name, name,
          [&tree](std::span<const float> obs) {
            float a[1];
            tree.Act(obs, a);
            return static_cast<double>(a[0]);
          },
          &tree.nodes()};
}

TEST(PolicyMapTest, MountainCarContinuousSplitsAreExactAndClippedToTheirNode) {
  // Velocity <= 0.01 ? (Position <= -0.5 ? -1 : -0.2) : 1
  const students::RegressionTree tree = Tree(
      "MountainCarContinuous-v0",
      {Split(1, 0.01, 1, 2, 0.0), Split(0, -0.5, 3, 4, -0.5), Leaf(1.0), Leaf(-1.0), Leaf(-0.2)});
  absl::StatusOr<PolicyMap> map =
      ComputePolicyMap("MountainCarContinuous-v0", {AgentOf("tree-d2", tree)}, {.nx = 10, .ny = 8});
  ASSERT_TRUE(map.ok()) << map.status();
  EXPECT_EQ(map->action_name, "Force");
  EXPECT_TRUE(map->action_names.empty());
  EXPECT_FLOAT_EQ(map->x_low, -1.2f);
  EXPECT_FLOAT_EQ(map->y_high, 0.07f);
  ASSERT_EQ(map->panels.size(), 1u);
  const PolicyMapPanel& p = map->panels[0];
  ASSERT_EQ(p.values.size(), 80u);
  // Row 0 is the lowest velocity, column 0 the lowest position.
  EXPECT_DOUBLE_EQ(p.values[0], -1.0);
  EXPECT_NEAR(p.values[9], -0.2, 1e-6);
  EXPECT_DOUBLE_EQ(p.values[79], 1.0);
  ASSERT_EQ(p.splits.size(), 2u);
  EXPECT_NEAR(p.splits[0][1], 0.01, 1e-12);  // the root: across the whole map
  EXPECT_NEAR(p.splits[0][0], -1.2, 1e-6);
  EXPECT_NEAR(p.splits[0][2], 0.6, 1e-6);
  EXPECT_DOUBLE_EQ(p.splits[1][0], -0.5);  // its left child: below the root's line only
  EXPECT_NEAR(p.splits[1][1], -0.07, 1e-6);
  EXPECT_NEAR(p.splits[1][3], 0.01, 1e-12);
  // Three episodes of at most 999 steps (a reset point and one point a step).
  ASSERT_EQ(p.trajectories.size(), 3u);
  for (const auto& line : p.trajectories) {
    EXPECT_GE(line.size(), 2u);
    EXPECT_LE(line.size(), 1000u);
    EXPECT_GE(line[0].first, -0.6);  // Gymnasium resets the position in [-0.6, -0.4]
    EXPECT_LE(line[0].first, -0.4);
  }
}

TEST(PolicyMapTest, PendulumBoundariesFollowTheLeavesOverTheAngle) {
  // Sine of theta <= 0 ? 2 : -2: the leaves change at theta = 0 (and at +-pi, the map's edges).
  const students::RegressionTree tree =
      Tree("Pendulum-v1", {Split(1, 0.0, 1, 2, 0.0), Leaf(2.0), Leaf(-2.0)});
  absl::StatusOr<PolicyMap> map = ComputePolicyMap("Pendulum-v1", {AgentOf("tree-d1", tree)},
                                                   {.nx = 64, .ny = 16, .trajectories = 2});
  ASSERT_TRUE(map.ok()) << map.status();
  EXPECT_DOUBLE_EQ(map->x_low, -std::numbers::pi);
  EXPECT_DOUBLE_EQ(map->y_high, 8.0);
  const PolicyMapPanel& p = map->panels[0];
  EXPECT_DOUBLE_EQ(p.values[0], 2.0);    // theta just above -pi: sin < 0
  EXPECT_DOUBLE_EQ(p.values[63], -2.0);  // theta just below pi: sin > 0
  ASSERT_EQ(p.splits.size(), 1u);        // one vertical run over every row
  EXPECT_NEAR(p.splits[0][0], 0.0, 1e-12);
  EXPECT_NEAR(p.splits[0][2], 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(p.splits[0][1], -8.0);
  EXPECT_DOUBLE_EQ(p.splits[0][3], 8.0);
  // Polylines never jump across the map where the angle wraps.
  ASSERT_GE(p.trajectories.size(), 2u);
  for (const auto& line : p.trajectories) {
    for (size_t i = 1; i < line.size(); ++i) {
      EXPECT_LE(std::abs(line[i].first - line[i - 1].first), std::numbers::pi);
    }
  }
}

TEST(PolicyMapTest, DiscreteActionsAreIndicesAndTheTeacherHasNoSplits) {
  const MapAgent teacher{"teacher", "PPO teacher",
                         [](std::span<const float> obs) { return obs[1] < 0 ? 0.0 : 2.0; }};
  const PolicyMapOptions options{.nx = 4, .ny = 4, .trajectories = 1};
  absl::StatusOr<PolicyMap> a = ComputePolicyMap("MountainCar-v0", {teacher}, options);
  ASSERT_TRUE(a.ok()) << a.status();
  EXPECT_EQ(a->action_names, (**envs::FindEnv("MountainCar-v0")).action_names);
  EXPECT_EQ(a->panels[0].values,
            (std::vector<double>{0, 0, 0, 0, 0, 0, 0, 0, 2, 2, 2, 2, 2, 2, 2, 2}));
  EXPECT_TRUE(a->panels[0].splits.empty());
  ASSERT_EQ(a->panels[0].trajectories.size(), 1u);
  // Deterministic: the same episodes again.
  absl::StatusOr<PolicyMap> b = ComputePolicyMap("MountainCar-v0", {teacher}, options);
  EXPECT_EQ(a->panels[0].trajectories, b->panels[0].trajectories);

  const std::string script = GnuplotScript(*a, "title", "m.svg", "m.png");
  EXPECT_THAT(script, HasSubstr("$map0 matrix using"));
  EXPECT_THAT(script, HasSubstr("with image"));
  EXPECT_THAT(script, HasSubstr("keyentry"));  // the actions are named in a key
  EXPECT_THAT(script, HasSubstr("\"Accelerate to the left\""));
  EXPECT_THAT(script, HasSubstr("set cbrange [-0.5:2.5]"));
  EXPECT_THAT(script, ::testing::Not(HasSubstr("$splits0")));
  EXPECT_THAT(script, HasSubstr("$paths0"));
}

TEST(PolicyMapTest, ContinuousScriptsDrawSplitsOverTheActionBox) {
  const students::RegressionTree tree =
      Tree("MountainCarContinuous-v0", {Split(1, 0.0, 1, 2, 0.0), Leaf(-1.0), Leaf(1.0)});
  absl::StatusOr<PolicyMap> map =
      ComputePolicyMap("MountainCarContinuous-v0", {AgentOf("tree-d1", tree)},
                       {.nx = 8, .ny = 8, .trajectories = 0});
  ASSERT_TRUE(map.ok()) << map.status();
  EXPECT_TRUE(map->panels[0].trajectories.empty());
  const std::string script = GnuplotScript(*map, "title", "m.svg", "m.png");
  EXPECT_THAT(script, HasSubstr("set cbrange [-1:1]"));
  EXPECT_THAT(script, HasSubstr("set cblabel \"Force\""));
  EXPECT_THAT(script, HasSubstr("$splits0 using 1:2 with lines"));
  EXPECT_THAT(script, ::testing::Not(HasSubstr("$paths0")));
  EXPECT_THAT(script, ::testing::Not(HasSubstr("keyentry")));
}

TEST(PolicyMapTest, RefusesWhatItCannotDraw) {
  const MapAgent agent{"a", "a", [](std::span<const float>) { return 0.0; }};
  EXPECT_FALSE(HasPolicyMap("CartPole-v1"));
  EXPECT_TRUE(HasPolicyMap("Pendulum-v1"));
  EXPECT_EQ(ComputePolicyMap("CartPole-v1", {agent}).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(ComputePolicyMap("MountainCar-v0", {agent}, {.nx = 1}).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(ComputePolicyMap("MountainCar-v0", {agent}, {.trajectories = 101}).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(ComputePolicyMap("MountainCar-v0", {MapAgent{"b", "b", nullptr}}).status().code(),
            absl::StatusCode::kInvalidArgument);
  // A split on a feature the environment does not have.
  const std::vector<students::TreeNode> nodes = {Split(5, 0.0, 1, 2, 0.0), Leaf(0), Leaf(1)};
  EXPECT_THAT(
      std::string(
          ComputePolicyMap("MountainCar-v0", {{"t", "t", agent.act, &nodes}}).status().message()),
      HasSubstr("feature 5"));
}

}  // namespace
}  // namespace xrl::report
