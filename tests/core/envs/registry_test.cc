#include "core/envs/registry.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

namespace xrl::envs {
namespace {

TEST(RegistryTest, ListsTheThreeEnvironmentsWithGymnasiumLimits) {
  const auto& specs = RegisteredEnvs();
  ASSERT_EQ(specs.size(), 3u);
  EXPECT_EQ(specs[0].id, "CartPole-v1");
  EXPECT_EQ(specs[0].max_episode_steps, 500);
  EXPECT_EQ(specs[0].reward_threshold, 475.0);
  EXPECT_EQ(specs[1].id, "MountainCar-v0");
  EXPECT_EQ(specs[1].max_episode_steps, 200);
  EXPECT_EQ(specs[1].reward_threshold, -110.0);
  EXPECT_EQ(specs[2].id, "Acrobot-v1");
  EXPECT_EQ(specs[2].max_episode_steps, 500);
  EXPECT_EQ(specs[2].reward_threshold, -100.0);
}

TEST(RegistryTest, ListsTheTwoContinuousEnvironmentsWithBoxActions) {
  const auto& specs = ContinuousEnvs();
  ASSERT_EQ(specs.size(), 2u);
  const EnvSpec& pendulum = specs[0];
  EXPECT_EQ(pendulum.id, "Pendulum-v1");
  EXPECT_EQ(pendulum.max_episode_steps, 200);
  EXPECT_FALSE(pendulum.has_reward_threshold);
  EXPECT_TRUE(pendulum.continuous_actions());
  EXPECT_EQ(pendulum.num_actions(), 0);
  EXPECT_EQ(pendulum.action_box.low, std::vector<float>{-2.f});
  EXPECT_EQ(pendulum.action_box.high, std::vector<float>{2.f});
  EXPECT_EQ(pendulum.action_names, std::vector<std::string>{"Torque"});
  EXPECT_EQ(pendulum.observation_names,
            (std::vector<std::string>{"Cosine of theta", "Sine of theta", "Angular velocity"}));
  EXPECT_EQ(pendulum.observation_space.high, (std::vector<float>{1.f, 1.f, 8.f}));
  const EnvSpec& car = specs[1];
  EXPECT_EQ(car.id, "MountainCarContinuous-v0");
  EXPECT_EQ(car.max_episode_steps, 999);
  EXPECT_TRUE(car.has_reward_threshold);
  EXPECT_EQ(car.reward_threshold, 90.0);
  EXPECT_EQ(car.action_box.low, std::vector<float>{-1.f});
  EXPECT_EQ(car.action_box.high, std::vector<float>{1.f});
  EXPECT_EQ(car.action_names, std::vector<std::string>{"Force"});
  EXPECT_EQ(car.observation_names, (std::vector<std::string>{"Position", "Velocity"}));
  EXPECT_EQ(car.observation_space.low, (std::vector<float>{-1.2f, -0.07f}));
  for (const EnvSpec& spec : RegisteredEnvs()) {
    EXPECT_FALSE(spec.continuous_actions()) << spec.id;
    EXPECT_EQ(spec.action_dim(), 0) << spec.id;
  }
}

TEST(RegistryTest, NamesMatchDimensions) {
  std::vector<EnvSpec> all = RegisteredEnvs();
  all.insert(all.end(), ContinuousEnvs().begin(), ContinuousEnvs().end());
  for (const EnvSpec& listed : all) {
    const EnvSpec& spec = **FindEnv(listed.id);
    SCOPED_TRACE(spec.id);
    EXPECT_EQ(static_cast<int>(spec.observation_names.size()), spec.obs_dim());
    EXPECT_EQ(static_cast<int>(spec.action_names.size()),
              spec.continuous_actions() ? spec.action_dim() : spec.num_actions());
    EXPECT_EQ(spec.observation_space.low.size(), spec.observation_space.high.size());
    auto env = MakeEnv(spec.id);
    ASSERT_TRUE(env.ok());
    EXPECT_EQ((*env)->state_dim(), spec.state_dim());
    EXPECT_EQ(&(*env)->spec(), &spec);
  }
  EXPECT_EQ(RegisteredEnvs()[0].observation_names[2], "Pole Angle");
  EXPECT_EQ(RegisteredEnvs()[1].action_names[1], "Don't accelerate");
  EXPECT_EQ(RegisteredEnvs()[2].observation_names[5], "Angular velocity of theta2");
}

TEST(RegistryTest, CartPoleBoundsAreGymnasiums) {
  const EnvSpec& spec = **FindEnv("CartPole-v1");
  EXPECT_EQ(spec.observation_space.high[0], 4.8f);
  EXPECT_TRUE(std::isinf(spec.observation_space.high[1]));
  EXPECT_EQ(spec.observation_space.high[2], static_cast<float>(2 * 0.20943951023931953));
}

TEST(RegistryTest, UnknownIdListsKnownIds) {
  const auto spec = FindEnv("Pong-v5");
  ASSERT_FALSE(spec.ok());
  // Issue 15: an id is bad input, like an enum value, never NOT_FOUND (kept for stored things).
  EXPECT_EQ(spec.status().code(), absl::StatusCode::kInvalidArgument);
  for (const char* id : {"Pong-v5", "CartPole-v1", "MountainCar-v0", "Acrobot-v1", "Pendulum-v1",
                         "MountainCarContinuous-v0"}) {
    EXPECT_NE(spec.status().message().find(id), std::string::npos) << spec.status();
  }
  EXPECT_EQ(MakeEnv("cartpole").status().code(), absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace xrl::envs
