#include "core/data/collector.h"

#include <gtest/gtest.h>

#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/envs/registry.h"
#include "core/rl/continuous_policy.h"
#include "core/rl/ppo_trainer.h"
#include "tests/fake_policies.h"

namespace xrl::data {
namespace {

// The same torque everywhere in `env_id` (one action component), with an optional critic.
class ConstantTorque final : public rl::ContinuousPolicy {
 public:
  ConstantTorque(std::string env_id, int obs_dim, float torque,
                 std::optional<double> value = std::nullopt)
      : id_(std::move(env_id)), obs_dim_(obs_dim), torque_(torque), value_(value) {}
  const std::string& env_id() const override { return id_; }
  int obs_dim() const override { return obs_dim_; }
  int action_dim() const override { return 1; }
  void Act(std::span<const float>, std::span<float> action) const override { action[0] = torque_; }
  std::optional<double> StateValue(std::span<const float>) const override { return value_; }

 private:
  std::string id_;
  int obs_dim_;
  float torque_;
  std::optional<double> value_;
};

TEST(CollectorTest, RecordsStepsWithEpisodeSeedsPlusK) {
  const xrl::testing::ConstantPolicy left("CartPole-v1", 4, 2, 0);  // falls within ~10 steps
  auto d = Collect(left, {500, 20000});
  ASSERT_TRUE(d.ok()) << d.status();
  EXPECT_EQ(d->size(), 500);
  EXPECT_TRUE(d->Validate().ok());
  ASSERT_GT(d->episode_ids.back(), 10);
  // Episode k starts from reset(seed = 20000 + k).
  auto env = *envs::MakeEnv("CartPole-v1");
  std::vector<float> obs(4);
  for (int i = 0; i < d->size(); ++i) {
    if (i == 0 || d->episode_ids[i] != d->episode_ids[i - 1]) {
      env->Reset(20000 + d->episode_ids[i], obs);
      ASSERT_EQ(std::vector<float>(d->row(i).begin(), d->row(i).end()), obs) << "row " << i;
    }
  }
  // A plain policy's probabilities are one-hot; it has no value estimate.
  EXPECT_EQ(d->probs[0], 1.0);
  EXPECT_EQ(d->probs[1], 0.0);
  EXPECT_TRUE(d->values.empty());
}

TEST(CollectorTest, SameSeedSameDatasetAndTeacherExtras) {
  rl::PpoConfig c = *rl::PpoPreset("CartPole-v1");
  c.total_timesteps = 512;
  const rl::PpoTeacher teacher = TrainPpo(c)->teacher;
  auto a = Collect(teacher, {300, 7});
  auto b = Collect(teacher, {300, 7});
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->obs, b->obs);
  EXPECT_EQ(a->actions, b->actions);
  ASSERT_EQ(a->values.size(), 300u);
  ASSERT_EQ(a->probs.size(), 600u);
  EXPECT_NEAR(a->probs[0] + a->probs[1], 1.0, 1e-6);
  EXPECT_EQ(a->values[0], teacher.Value(a->row(0)));
  EXPECT_FALSE(Collect(teacher, {0, 7}).ok());
}

TEST(CollectorTest, BoxPolicyEpisodesStartFromSeedPlusK) {
  // Pendulum-v1 never terminates: episodes are its 200-step time limit.
  const ConstantTorque push("Pendulum-v1", 3, 0.75f, -3.5);
  auto d = Collect(push, {450, 99});
  ASSERT_TRUE(d.ok()) << d.status();
  EXPECT_EQ(d->size(), 450);
  EXPECT_EQ(d->action_dim, 1);
  EXPECT_TRUE(d->Validate().ok());
  EXPECT_EQ(d->actions, std::vector<float>(450, 0.75f));
  EXPECT_EQ(d->values, std::vector<double>(450, -3.5));
  auto env = *envs::MakeEnv("Pendulum-v1");
  std::vector<float> obs(3);
  for (int k = 0; k < 3; ++k) {
    const int first = 200 * k;
    EXPECT_EQ(d->episode_ids[first], k);
    if (k > 0) {
      EXPECT_EQ(d->episode_ids[first - 1], k - 1);
    }
    env->Reset(99 + k, obs);
    EXPECT_EQ(std::vector<float>(d->row(first).begin(), d->row(first).end()), obs)
        << "row " << first;
  }
  // The template and the former name give the same bits.
  auto again = Collect(push, {450, 99});
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again->obs, d->obs);
  EXPECT_EQ(Collect<rl::Box>(push, {450, 99})->obs, d->obs);
}

TEST(CollectorTest, APolicyOfTheOtherKindOrShapeIsRefused) {
  auto error = [](const auto& policy) {
    auto d = Collect(policy, {10, 0});
    EXPECT_EQ(d.status().code(), absl::StatusCode::kInvalidArgument);
    return std::string(d.status().message());
  };
  EXPECT_EQ(error(ConstantTorque("CartPole-v1", 4, 0.f)),
            "policy shapes do not fit CartPole-v1 (continuous actions needed)");
  EXPECT_EQ(error(xrl::testing::ConstantPolicy("Pendulum-v1", 3, 2, 0)),
            "policy shapes do not fit Pendulum-v1 (discrete actions needed)");
  EXPECT_EQ(error(xrl::testing::ConstantPolicy("CartPole-v1", 4, 3, 0)),
            "policy shapes do not fit CartPole-v1 (discrete actions needed)");
  EXPECT_EQ(error(ConstantTorque("Pendulum-v1", 2, 0.f)),
            "policy shapes do not fit Pendulum-v1 (continuous actions needed)");
}

}  // namespace
}  // namespace xrl::data
