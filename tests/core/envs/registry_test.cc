#include "core/envs/registry.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/envs/cartpole.h"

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

// A run-time entry whose instances are CartPole's dynamics under another id.
EnvEntry CartPoleTwin(const std::string& id) {
  EnvEntry entry;
  entry.spec = *FindEnv("CartPole-v1").value();
  entry.spec.id = id;
  entry.source = "test";
  entry.make_env = [](const EnvSpec& spec) -> absl::StatusOr<std::unique_ptr<Env>> {
    return std::unique_ptr<Env>(std::make_unique<CartPole>(spec));
  };
  return entry;
}

TEST(EnvRegistryTest, RunTimeEntriesAreFoundMadeListedAndRemoved) {
  EnvRegistry registry;
  EXPECT_EQ(registry.Find("Twin-v0").status().code(), absl::StatusCode::kInvalidArgument);
  ASSERT_TRUE(registry.Add(CartPoleTwin("Twin-v0")).ok());
  absl::StatusOr<const EnvSpec*> spec = registry.Find("Twin-v0");
  ASSERT_TRUE(spec.ok());
  EXPECT_EQ((*spec)->id, "Twin-v0");
  absl::StatusOr<std::unique_ptr<Env>> env = registry.Make("Twin-v0");
  ASSERT_TRUE(env.ok());
  EXPECT_EQ(&(*env)->spec(), *spec);
  EXPECT_EQ(registry.Find("Nope").status().message(),
            "unknown environment 'Nope'; known environments: CartPole-v1, MountainCar-v0, "
            "Acrobot-v1, Pendulum-v1, MountainCarContinuous-v0, Twin-v0");
  ASSERT_EQ(registry.RuntimeEntries().size(), 1u);
  EXPECT_EQ(registry.RuntimeEntries()[0].second, "test");
  ASSERT_TRUE(registry.Remove("Twin-v0").ok());
  EXPECT_EQ(registry.Remove("Twin-v0").code(), absl::StatusCode::kNotFound);
  EXPECT_FALSE(registry.Find("Twin-v0").ok());
  // The removed spec stays valid for instances made before.
  EXPECT_EQ((*env)->spec().id, "Twin-v0");
}

TEST(EnvRegistryTest, BuiltinIdsCannotBeShadowedOrRemoved) {
  EnvRegistry registry;
  absl::Status s = registry.Add(CartPoleTwin("CartPole-v1"));
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("built-in"), std::string::npos) << s;
  EXPECT_EQ(registry.Remove("Acrobot-v1").code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(registry.Add(CartPoleTwin("")).code(), absl::StatusCode::kInvalidArgument);
}

TEST(EnvRegistryTest, TheResolverAnswersAMissOnce) {
  EnvRegistry registry;
  int calls = 0;
  registry.SetResolver([&calls](std::string_view id) -> std::optional<EnvEntry> {
    ++calls;
    if (id != "Shared-v0") return std::nullopt;
    return CartPoleTwin("Shared-v0");
  });
  EXPECT_TRUE(registry.Find("Shared-v0").ok());
  EXPECT_TRUE(registry.Make("Shared-v0").ok());
  EXPECT_EQ(calls, 1);
  EXPECT_FALSE(registry.Find("Other-v0").ok());
  EXPECT_EQ(calls, 2);
}

// A run-time twin steps exactly as the built-in, and the built-ins' free functions still work.
TEST(EnvRegistryTest, TwinStepsAsTheBuiltin) {
  EnvRegistry registry;
  ASSERT_TRUE(registry.Add(CartPoleTwin("Twin-v0")).ok());
  std::unique_ptr<Env> twin = *registry.Make("Twin-v0");
  std::unique_ptr<Env> builtin = *MakeEnv("CartPole-v1");
  std::vector<float> a(4), b(4);
  twin->Reset(7, a);
  builtin->Reset(7, b);
  EXPECT_EQ(a, b);
  for (int t = 0; t < 20; ++t) {
    const StepResult ra = twin->Step(t % 2, a);
    const StepResult rb = builtin->Step(t % 2, b);
    EXPECT_EQ(a, b);
    EXPECT_EQ(ra.reward, rb.reward);
    EXPECT_EQ(ra.terminated, rb.terminated);
  }
}

}  // namespace
}  // namespace xrl::envs
