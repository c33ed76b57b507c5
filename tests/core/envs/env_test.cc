// Properties every environment must have (envpool's triad plus cloning and the time limit).
#include "core/envs/env.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "core/envs/registry.h"
#include "core/random/pcg64.h"
#include "tests/env_param_name.h"

namespace xrl::envs {
namespace {

struct Trace {
  std::vector<std::vector<double>> states;
  std::vector<double> rewards;
  bool operator==(const Trace&) const = default;
};

// Runs `steps` random actions (from `action_seed`), resetting after each episode without a seed.
Trace RunRandom(Env& env, uint64_t seed, uint64_t action_seed, int steps) {
  random::Pcg64 actions(action_seed);
  std::vector<float> obs(env.obs_dim());
  Trace trace;
  env.Reset(seed, obs);
  for (int t = 0; t < steps; ++t) {
    const int a = static_cast<int>(actions.NextUint64() % env.num_actions());
    const StepResult r = env.Step(a, obs);
    trace.states.push_back(env.GetState());
    trace.rewards.push_back(r.reward);
    if (r.terminated || r.truncated) env.Reset(std::nullopt, obs);
  }
  return trace;
}

class EnvPropertyTest : public ::testing::TestWithParam<std::string> {
 protected:
  std::unique_ptr<Env> Make() {
    absl::StatusOr<std::unique_ptr<Env>> env = MakeEnv(GetParam());
    EXPECT_TRUE(env.ok());
    return *std::move(env);
  }
};

TEST_P(EnvPropertyTest, SameSeedGivesSameTrajectory) {
  auto a = Make();
  auto b = Make();
  EXPECT_EQ(RunRandom(*a, 5, 9, 2000), RunRandom(*b, 5, 9, 2000));
}

TEST_P(EnvPropertyTest, DifferentSeedsDiffer) {
  auto a = Make();
  auto b = Make();
  std::vector<float> obs_a(a->obs_dim()), obs_b(b->obs_dim());
  a->Reset(1, obs_a);
  b->Reset(2, obs_b);
  EXPECT_NE(a->GetState(), b->GetState());
  EXPECT_NE(RunRandom(*a, 1, 9, 300), RunRandom(*b, 2, 9, 300));
}

TEST_P(EnvPropertyTest, ObservationsStayWithinBounds) {
  auto env = Make();
  random::Pcg64 actions(11);
  std::vector<float> obs(env->obs_dim());
  env->Reset(3, obs);
  ASSERT_TRUE(env->spec().observation_space.Contains(obs));
  for (int t = 0; t < 5000; ++t) {
    const StepResult r =
        env->Step(static_cast<int>(actions.NextUint64() % env->num_actions()), obs);
    ASSERT_TRUE(env->spec().observation_space.Contains(obs)) << "step " << t;
    if (r.terminated || r.truncated) {
      env->Reset(std::nullopt, obs);
      ASSERT_TRUE(env->spec().observation_space.Contains(obs));
    }
  }
}

TEST_P(EnvPropertyTest, UnseededResetContinuesTheGenerator) {
  auto env = Make();
  std::vector<float> obs(env->obs_dim());
  env->Reset(42, obs);
  const std::vector<double> first = env->GetState();
  env->Reset(std::nullopt, obs);
  EXPECT_NE(env->GetState(), first);
  env->Reset(42, obs);
  EXPECT_EQ(env->GetState(), first);
}

TEST_P(EnvPropertyTest, TimeLimitTruncatesAtMaxEpisodeSteps) {
  auto env = Make();
  std::vector<float> obs(env->obs_dim());
  const int limit = env->spec().max_episode_steps;
  ASSERT_GT(limit, 0);
  // From a fixed state, ignore termination (the environments keep stepping) and count.
  env->Reset(0, obs);
  StepResult r;
  for (int t = 1; t <= limit; ++t) {
    r = env->Step(0, obs);
    ASSERT_EQ(r.truncated, t == limit) << "step " << t;
  }
  EXPECT_EQ(env->elapsed_steps(), limit);
  env->set_max_episode_steps(0);
  EXPECT_FALSE(env->Step(0, obs).truncated);
}

TEST_P(EnvPropertyTest, CloneIsIndependentAndIdentical) {
  auto env = Make();
  std::vector<float> obs(env->obs_dim());
  env->Reset(17, obs);
  env->Step(1, obs);
  std::unique_ptr<Env> copy = env->Clone();
  EXPECT_EQ(copy->GetState(), env->GetState());
  EXPECT_EQ(copy->elapsed_steps(), env->elapsed_steps());
  std::vector<float> obs_copy(copy->obs_dim());
  const std::vector<double> before = env->GetState();
  copy->Step(0, obs_copy);
  EXPECT_EQ(env->GetState(), before);
  env->Step(0, obs);
  EXPECT_EQ(env->GetState(), copy->GetState());
  // The generator is copied too: the next unseeded resets agree.
  env->Reset(std::nullopt, obs);
  copy->Reset(std::nullopt, obs_copy);
  EXPECT_EQ(env->GetState(), copy->GetState());
}

TEST_P(EnvPropertyTest, SetStateRejectsWrongLengthAndNonFinite) {
  auto env = Make();
  std::vector<float> obs(env->obs_dim());
  env->Reset(0, obs);
  const std::vector<double> kept = env->GetState();
  std::vector<double> too_long(env->state_dim() + 1, 0.0);
  absl::Status s = env->SetState(too_long, obs);
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("needs"), std::string::npos) << s;
  std::vector<double> nan_state(env->state_dim(), 0.0);
  nan_state.back() = std::nan("");
  s = env->SetState(nan_state, obs);
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find(env->spec().state_names.back()), std::string::npos) << s;
  EXPECT_EQ(env->GetState(), kept);  // a rejected state changes nothing
}

TEST_P(EnvPropertyTest, ValidateActionNamesTheRange) {
  auto env = Make();
  EXPECT_TRUE(env->ValidateAction(0).ok());
  EXPECT_TRUE(env->ValidateAction(env->num_actions() - 1).ok());
  const absl::Status s = env->ValidateAction(env->num_actions());
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("0.." + std::to_string(env->num_actions() - 1)), std::string::npos);
  EXPECT_FALSE(env->ValidateAction(-1).ok());
}

INSTANTIATE_TEST_SUITE_P(AllEnvs, EnvPropertyTest,
                         ::testing::Values("CartPole-v1", "MountainCar-v0", "Acrobot-v1"),
                         xrl::testing::EnvParamName);

// Gymnasium's CartPole pays 0.0 for out-of-bounds steps after termination until reset.
TEST(CartPoleTest, RewardIsZeroAfterTerminationUntilReset) {
  auto env = *MakeEnv("CartPole-v1");
  std::vector<float> obs(4);
  ASSERT_TRUE(env->SetState(std::vector<double>{2.39, 1.0, 0.0, 0.0}, obs).ok());
  StepResult r = env->Step(1, obs);
  ASSERT_TRUE(r.terminated);
  EXPECT_EQ(r.reward, 1.0);
  r = env->Step(1, obs);
  EXPECT_TRUE(r.terminated);
  EXPECT_EQ(r.reward, 0.0);
  env->Reset(0, obs);
  EXPECT_FALSE(env->already_terminated());
}

}  // namespace
}  // namespace xrl::envs
