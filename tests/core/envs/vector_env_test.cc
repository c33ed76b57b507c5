#include "core/envs/vector_env.h"

#include <gtest/gtest.h>

#include <vector>

#include "core/envs/registry.h"

namespace xrl::envs {
namespace {

TEST(VectorEnvTest, RejectsBadSizeAndUnknownId) {
  auto bad = VectorEnv::Create("CartPole-v1", 0);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("num_envs"), std::string::npos);
  EXPECT_EQ(VectorEnv::Create("Nope-v0", 2).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(VectorEnvTest, EnvIResetsWithSeedPlusI) {
  auto vec = *VectorEnv::Create("CartPole-v1", 3);
  vec.Reset(100);
  for (int i = 0; i < 3; ++i) {
    auto single = *MakeEnv("CartPole-v1");
    std::vector<float> obs(4);
    single->Reset(100 + i, obs);
    EXPECT_EQ(std::vector<float>(vec.obs(i).begin(), vec.obs(i).end()), obs);
  }
}

// Matches single environments stepped by hand with the same auto-reset rule, and keeps the final
// observation of every ended episode.
TEST(VectorEnvTest, AutoResetKeepsFinalObservation) {
  constexpr int kN = 2;
  auto vec = *VectorEnv::Create("CartPole-v1", kN);
  vec.Reset(7);
  std::vector<std::unique_ptr<Env>> refs;
  std::vector<std::vector<float>> ref_obs(kN, std::vector<float>(4));
  for (int i = 0; i < kN; ++i) {
    refs.push_back(*MakeEnv("CartPole-v1"));
    refs[i]->Reset(7 + i, ref_obs[i]);
  }
  int episodes_ended = 0;
  for (int t = 0; t < 600; ++t) {
    const std::vector<int> actions = {t % 2, (t / 3) % 2};
    vec.Step(actions);
    for (int i = 0; i < kN; ++i) {
      const StepResult r = refs[i]->Step(actions[i], ref_obs[i]);
      EXPECT_EQ(vec.result(i).reward, r.reward);
      EXPECT_EQ(vec.result(i).terminated, r.terminated);
      EXPECT_EQ(vec.result(i).truncated, r.truncated);
      if (r.terminated || r.truncated) {
        ++episodes_ended;
        EXPECT_EQ(std::vector<float>(vec.final_obs(i).begin(), vec.final_obs(i).end()), ref_obs[i]);
        refs[i]->Reset(std::nullopt, ref_obs[i]);
      }
      ASSERT_EQ(std::vector<float>(vec.obs(i).begin(), vec.obs(i).end()), ref_obs[i]);
    }
  }
  EXPECT_GT(episodes_ended, 2);
}

TEST(VectorEnvTest, TruncationIsReportedSeparately) {
  auto vec = *VectorEnv::Create("MountainCar-v0", 1);
  vec.Reset(0);
  const std::vector<int> noop = {1};
  for (int t = 1; t <= 200; ++t) {
    vec.Step(noop);
    ASSERT_EQ(vec.result(0).truncated, t == 200);
    ASSERT_FALSE(vec.result(0).terminated);
  }
  EXPECT_EQ(vec.env(0).elapsed_steps(), 0);  // already auto-reset
}

// Continuous actions: row i of the action matrix steps environment i, and an ended episode
// (Pendulum's time limit) auto-resets with its final observation kept.
TEST(VectorEnvTest, ContinuousStepsRowsAndAutoResets) {
  constexpr int kN = 2;
  auto vec = *VectorEnv::Create("Pendulum-v1", kN);
  ASSERT_EQ(vec.action_dim(), 1);
  vec.Reset(3);
  std::vector<std::unique_ptr<Env>> refs;
  std::vector<std::vector<float>> ref_obs(kN, std::vector<float>(3));
  for (int i = 0; i < kN; ++i) {
    refs.push_back(*MakeEnv("Pendulum-v1"));
    refs[i]->Reset(3 + i, ref_obs[i]);
  }
  const std::vector<float> actions = {1.5f, -0.5f};
  for (int t = 1; t <= 200; ++t) {
    vec.Step(std::span<const float>(actions));
    for (int i = 0; i < kN; ++i) {
      const StepResult r = refs[i]->Step(std::span<const float>(&actions[i], 1), ref_obs[i]);
      ASSERT_EQ(vec.result(i).reward, r.reward) << "env " << i << " step " << t;
      ASSERT_EQ(vec.result(i).truncated, t == 200);
      if (t == 200) {
        EXPECT_EQ(std::vector<float>(vec.final_obs(i).begin(), vec.final_obs(i).end()), ref_obs[i]);
      } else {
        ASSERT_EQ(std::vector<float>(vec.obs(i).begin(), vec.obs(i).end()), ref_obs[i]);
      }
    }
  }
  EXPECT_EQ(vec.env(0).elapsed_steps(), 0);  // reset after the time limit
}

}  // namespace
}  // namespace xrl::envs
