#include "core/data/collector.h"

#include <gtest/gtest.h>

#include "core/envs/registry.h"
#include "core/rl/ppo_trainer.h"
#include "tests/fake_policies.h"

namespace xrl::data {
namespace {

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

}  // namespace
}  // namespace xrl::data
