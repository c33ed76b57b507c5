// PpoTeacherBase: what both PPO teachers share, tested on one of each kind — the JSON keys and
// their checks read once, the critic's value in raw units, equality.
#include "core/rl/ppo_teacher_base.h"

#include <gtest/gtest.h>

#include <set>
#include <string>
#include <vector>

#include "core/random/pcg64.h"
#include "core/rl/gaussian_ppo_teacher.h"
#include "core/rl/mlp_json.h"
#include "core/rl/ppo_teacher.h"

namespace xrl::rl {
namespace {

nn::Mlp Net(int in, int out, uint64_t seed) {
  nn::Mlp m(in, {8}, out, nn::Activation::kTanh);
  random::Pcg64 rng(seed);
  m.InitOrthogonal(rng, 1.0, 1.0);
  return m;
}

PpoTeacher Discrete() {  // CartPole-v1: obs 4, 2 actions
  PpoConfig c;
  c.hidden = {8};
  return PpoTeacher(c, Net(4, 2, 1), Net(4, 1, 2), std::nullopt);
}

GaussianPpoTeacher Continuous() {  // Pendulum-v1: obs 3, action 1
  GaussianPpoConfig c = *GaussianPpoZooPreset("Pendulum-v1");
  c.use_sde = false;
  c.ppo.hidden = {8};
  return GaussianPpoTeacher(c, Net(3, 1, 3), Net(3, 1, 4), Eigen::VectorXf::Constant(1, -0.5f),
                            std::nullopt);
}

std::set<std::string> Keys(const nlohmann::json& j) {
  std::set<std::string> keys;
  for (const auto& [k, v] : j.items()) keys.insert(k);
  return keys;
}

TEST(PpoTeacherBaseTest, BothKindsWriteTheSameKeysButTheGaussiansLogStd) {
  std::set<std::string> gaussian = Keys(Continuous().ToJson());
  EXPECT_EQ(gaussian.erase("log_std"), 1u);
  EXPECT_EQ(Keys(Discrete().ToJson()), gaussian);
  EXPECT_EQ(gaussian, (std::set<std::string>{"actor", "config", "critic", "env_id", "format",
                                             "obs_normalizer", "reward_scale", "version"}));
}

TEST(PpoTeacherBaseTest, RewardScaleIsOptionalForBothKinds) {
  // Files saved before the scale was recorded read as 1; the Gaussian reader used to refuse them.
  nlohmann::json d = Discrete().ToJson(), g = Continuous().ToJson();
  d.erase("reward_scale");
  g.erase("reward_scale");
  absl::StatusOr<PpoTeacher> dt = PpoTeacher::FromJson(d);
  absl::StatusOr<GaussianPpoTeacher> gt = GaussianPpoTeacher::FromJson(g);
  ASSERT_TRUE(dt.ok()) << dt.status();
  ASSERT_TRUE(gt.ok()) << gt.status();
  EXPECT_EQ(dt->reward_scale(), 1.0);
  EXPECT_EQ(gt->reward_scale(), 1.0);
  g["reward_scale"] = -2.0;
  EXPECT_NE(GaussianPpoTeacher::FromJson(g).status().message().find("reward_scale"),
            std::string::npos);
}

TEST(PpoTeacherBaseTest, ShapeErrorsNameTheEnvironmentsDimensionsForBothKinds) {
  nlohmann::json d = Discrete().ToJson(), g = Continuous().ToJson();
  d["actor"] = MlpToJson(Net(4, 3, 1));
  g["actor"] = MlpToJson(Net(3, 2, 1));
  EXPECT_EQ(PpoTeacher::FromJson(d).status().message(),
            "network shapes do not fit CartPole-v1 (obs 4, actions 2)");
  EXPECT_EQ(GaussianPpoTeacher::FromJson(g).status().message(),
            "network shapes do not fit Pendulum-v1 (obs 3, actions 1)");
}

TEST(PpoTeacherBaseTest, StateValueIsTheCriticInRawRewardUnits) {
  PpoTeacher d = Discrete();
  GaussianPpoTeacher g = Continuous();
  d.set_reward_scale(0.25);
  g.set_reward_scale(0.5);
  const std::vector<float> od = {0.1f, -0.2f, 0.03f, 0.4f}, og = {1.0f, 0.0f, 0.5f};
  EXPECT_EQ(*d.StateValue(od), d.Value(od) / 0.25);
  EXPECT_EQ(*g.StateValue(og), g.Value(og) / 0.5);
  Eigen::MatrixXf v;
  d.critic().Forward(Eigen::Map<const Eigen::MatrixXf>(od.data(), 4, 1), &v);
  EXPECT_EQ(d.Value(od), v(0, 0));  // no normaliser: the raw observation
}

TEST(PpoTeacherBaseTest, EqualComparesEveryLearntPartAndTheRewardScale) {
  EXPECT_TRUE(Discrete().Equal(Discrete()));
  EXPECT_TRUE(Continuous().Equal(Continuous()));
  PpoTeacher d = Discrete();
  d.set_reward_scale(2.0);
  EXPECT_FALSE(d.Equal(Discrete()));
  GaussianPpoConfig c = Continuous().config();
  const GaussianPpoTeacher other_std(c, Net(3, 1, 3), Net(3, 1, 4),
                                     Eigen::VectorXf::Constant(1, -0.4f), std::nullopt);
  EXPECT_FALSE(other_std.Equal(Continuous()));
  const GaussianPpoTeacher other_critic(c, Net(3, 1, 3), Net(3, 1, 5),
                                        Eigen::VectorXf::Constant(1, -0.5f), std::nullopt);
  EXPECT_FALSE(other_critic.Equal(Continuous()));
}

TEST(PpoTeacherBaseTest, JsonRoundTripsExactlyForBothKinds) {
  const PpoTeacher d = Discrete();
  const GaussianPpoTeacher g = Continuous();
  EXPECT_TRUE(PpoTeacher::FromJson(d.ToJson())->Equal(d));
  EXPECT_TRUE(GaussianPpoTeacher::FromJson(g.ToJson())->Equal(g));
  EXPECT_EQ(PpoTeacher::FromJson(d.ToJson())->ToJson().dump(), d.ToJson().dump());
  EXPECT_EQ(GaussianPpoTeacher::FromJson(g.ToJson())->ToJson().dump(), g.ToJson().dump());
}

}  // namespace
}  // namespace xrl::rl
