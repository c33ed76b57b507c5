// Gaussian PPO: presets, validation, determinism, saving, and the discrete/continuous boundary.
#include "core/rl/gaussian_ppo_trainer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "core/eval/evaluate.h"
#include "core/rl/ppo_trainer.h"

namespace xrl::rl {
namespace {

GaussianPpoConfig Tiny(bool use_sde) {
  GaussianPpoConfig c = *GaussianPpoZooPreset("Pendulum-v1");
  c.ppo.num_envs = 2;
  c.ppo.n_steps = 64;
  c.ppo.batch_size = 32;
  c.ppo.n_epochs = 2;
  c.ppo.total_timesteps = 256;
  c.ppo.hidden = {16, 16};
  c.use_sde = use_sde;
  c.ppo.seed = 7;
  return c;
}

TEST(GaussianPpoConfigTest, ZooPresetsAreTheZoosNumbers) {
  const GaussianPpoConfig p = *GaussianPpoZooPreset("Pendulum-v1");
  EXPECT_EQ(p.ppo.num_envs, 4);
  EXPECT_EQ(p.ppo.total_timesteps, 100000);
  EXPECT_EQ(p.ppo.n_steps, 1024);
  EXPECT_EQ(p.ppo.gamma, 0.9);
  EXPECT_EQ(p.ppo.gae_lambda, 0.95);
  EXPECT_EQ(p.ppo.learning_rate, 1e-3);
  EXPECT_FALSE(p.ppo.linear_lr);
  EXPECT_EQ(p.ppo.n_epochs, 10);
  EXPECT_EQ(p.ppo.clip_range, 0.2);
  EXPECT_TRUE(p.use_sde);
  EXPECT_EQ(p.sde_sample_freq, 4);
  EXPECT_TRUE(p.Validate().ok()) << p.Validate();
  const GaussianPpoConfig m = *GaussianPpoZooPreset("MountainCarContinuous-v0");
  EXPECT_TRUE(m.ppo.normalize_obs && m.ppo.normalize_reward);
  EXPECT_EQ(m.ppo.num_envs, 1);
  EXPECT_EQ(m.ppo.total_timesteps, 20000);
  EXPECT_EQ(m.ppo.n_steps, 8);
  EXPECT_EQ(m.ppo.gamma, 0.9999);
  EXPECT_EQ(m.ppo.gae_lambda, 0.9);
  EXPECT_EQ(m.ppo.learning_rate, 7.77e-5);
  EXPECT_EQ(m.ppo.ent_coef, 0.00429);
  EXPECT_EQ(m.ppo.clip_range, 0.1);
  EXPECT_EQ(m.ppo.vf_coef, 0.19);
  EXPECT_EQ(m.ppo.max_grad_norm, 5.0);
  EXPECT_EQ(m.log_std_init, -3.29);
  EXPECT_FALSE(m.ortho_init);
  EXPECT_TRUE(m.use_sde);
  EXPECT_TRUE(m.Validate().ok()) << m.Validate();
}

// xrl's presets differ from the Zoo's only where gaussian_ppo_config.h says so.
TEST(GaussianPpoConfigTest, XrlPresetsDifferOnlyWhereDocumented) {
  EXPECT_EQ(*GaussianPpoPreset("Pendulum-v1"), *GaussianPpoZooPreset("Pendulum-v1"));
  GaussianPpoConfig car = *GaussianPpoPreset("MountainCarContinuous-v0");
  EXPECT_EQ(car.ppo.eval_interval, 1000);
  EXPECT_EQ(car.ppo.eval_episodes, 50);
  EXPECT_EQ(car.ppo.eval_seed, 50000u);
  car.ppo.eval_interval = 0;
  car.ppo.eval_episodes = 20;
  EXPECT_EQ(car, *GaussianPpoZooPreset("MountainCarContinuous-v0"));
}

TEST(GaussianPpoConfigTest, DiscreteEnvironmentsAndBadFieldsAreRefused) {
  EXPECT_EQ(GaussianPpoZooPreset("CartPole-v1").status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(PpoZooPreset("Pendulum-v1").status().code(), absl::StatusCode::kInvalidArgument);
  GaussianPpoConfig c = Tiny(false);
  c.ppo.env_id = "Acrobot-v1";
  EXPECT_NE(c.Validate().message().find("discrete"), std::string::npos) << c.Validate();
  c = Tiny(true);
  c.sde_sample_freq = 0;
  EXPECT_NE(c.Validate().message().find("sde_sample_freq = 0"), std::string::npos);
  PpoConfig discrete = Tiny(false).ppo;
  const auto refused = TrainPpo(discrete);
  EXPECT_EQ(refused.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(refused.status().message().find("TrainGaussianPpo"), std::string::npos);
}

TEST(GaussianPpoConfigTest, JsonRoundTripAndUnknownKeys) {
  GaussianPpoConfig c = Tiny(true);
  c.log_std_init = -1.5;
  c.ortho_init = false;
  GaussianPpoConfig back;
  ASSERT_TRUE(ApplyJson(ToJson(c), &back).ok());
  EXPECT_EQ(back, c);
  const absl::Status s = ApplyJson({{"use_sde", true}, {"bogus", 1}}, &back);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("bogus"), std::string::npos) << s;
  EXPECT_EQ(back, c);  // unchanged
}

class GaussianPpoTrainerTest : public ::testing::TestWithParam<bool> {};

TEST_P(GaussianPpoTrainerTest, SameSeedSameTeacherAndTheFileRoundTrips) {
  const auto a = TrainGaussianPpo(Tiny(GetParam()));
  const auto b = TrainGaussianPpo(Tiny(GetParam()));
  ASSERT_TRUE(a.ok()) << a.status();
  ASSERT_TRUE(b.ok());
  EXPECT_TRUE(a->teacher.Equal(b->teacher));
  EXPECT_EQ(a->curve.size(), 2u);
  EXPECT_TRUE(std::isfinite(a->curve.back().entropy));
  GaussianPpoConfig other = Tiny(GetParam());
  other.ppo.seed = 8;
  EXPECT_FALSE(TrainGaussianPpo(other)->teacher.Equal(a->teacher));

  const auto back = GaussianPpoTeacher::FromJson(nlohmann::json::parse(a->teacher.ToJson().dump()));
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_TRUE(back->Equal(a->teacher));
  EXPECT_FALSE(GaussianPpoTeacher::FromJson(a->teacher.ToJson(), "MountainCarContinuous-v0").ok());

  // The greedy action is the clipped mean, and evaluation runs whole episodes.
  const std::vector<float> obs = {1.f, 0.f, 0.f};
  std::vector<float> mean(1), act(1);
  a->teacher.Mean(obs, mean);
  a->teacher.Act(obs, act);
  EXPECT_EQ(act[0], std::clamp(mean[0], -2.f, 2.f));
  EXPECT_EQ(a->teacher.LogSigma(obs).size(), 1u);
  const auto e = eval::Evaluate(a->teacher, {2, 10000});
  ASSERT_TRUE(e.ok()) << e.status();
  EXPECT_EQ(e->lengths, (std::vector<int>{200, 200}));
  EXPECT_FALSE(e->solved);  // Pendulum-v1 has no threshold
}

INSTANTIATE_TEST_SUITE_P(DiagonalAndSde, GaussianPpoTrainerTest, ::testing::Bool(),
                         [](const ::testing::TestParamInfo<bool>& p) {
                           return std::string(p.param ? "Sde" : "Diagonal");
                         });

}  // namespace
}  // namespace xrl::rl
