#include "core/rl/ppo_config.h"

#include <gtest/gtest.h>

namespace xrl::rl {
namespace {

TEST(PpoConfigTest, ZooPresetsAreTheZoosHyperparameters) {
  const PpoConfig cartpole = *PpoZooPreset("CartPole-v1");
  EXPECT_EQ(cartpole.num_envs, 8);
  EXPECT_EQ(cartpole.n_steps, 32);
  EXPECT_EQ(cartpole.batch_size, 256);
  EXPECT_EQ(cartpole.n_epochs, 20);
  EXPECT_EQ(cartpole.gamma, 0.98);
  EXPECT_EQ(cartpole.gae_lambda, 0.8);
  EXPECT_EQ(cartpole.learning_rate, 1e-3);
  EXPECT_TRUE(cartpole.linear_lr && cartpole.linear_clip);
  EXPECT_FALSE(cartpole.normalize_obs);
  EXPECT_EQ(cartpole.total_timesteps, 100000);
  const PpoConfig mc = *PpoZooPreset("MountainCar-v0");
  EXPECT_EQ(mc.num_envs, 16);
  EXPECT_EQ(mc.n_steps, 16);
  EXPECT_EQ(mc.batch_size, 64);
  EXPECT_EQ(mc.gae_lambda, 0.98);
  EXPECT_TRUE(mc.normalize_obs);
  EXPECT_EQ(mc.total_timesteps, 1000000);
  const PpoConfig acrobot = *PpoZooPreset("Acrobot-v1");
  EXPECT_EQ(acrobot.n_steps, 256);
  EXPECT_EQ(acrobot.gae_lambda, 0.94);
  EXPECT_EQ(acrobot.learning_rate, 3e-4);
  for (const PpoConfig& c : {cartpole, mc, acrobot}) {
    EXPECT_TRUE(c.Validate().ok()) << c.env_id;
    EXPECT_EQ(c.ent_coef, 0.0);
    EXPECT_EQ(c.vf_coef, 0.5);
    EXPECT_EQ(c.max_grad_norm, 0.5);
    EXPECT_EQ(c.hidden, (std::vector<int>{64, 64}));
    EXPECT_EQ(c.eval_interval, 0);
  }
  EXPECT_EQ(mc.n_epochs, 4);
  EXPECT_EQ(PpoZooPreset("Pong-v5").status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(PpoZooPreset("Pendulum-v1").status().code(), absl::StatusCode::kInvalidArgument);
}

// xrl's presets differ from the Zoo's only where documented in ppo_config.h.
TEST(PpoConfigTest, XrlPresetsChangeOnlyTheDocumentedFields) {
  EXPECT_EQ(ToJson(*PpoPreset("CartPole-v1")), ToJson(*PpoZooPreset("CartPole-v1")));
  PpoConfig mc = *PpoPreset("MountainCar-v0");
  EXPECT_EQ(mc.n_epochs, 10);
  EXPECT_FALSE(mc.normalize_reward);
  EXPECT_EQ(mc.eval_interval, 10000);
  EXPECT_EQ(mc.eval_episodes, 50);
  mc.n_epochs = 4;
  mc.normalize_reward = true;
  mc.eval_interval = 0;
  mc.eval_episodes = 20;
  EXPECT_EQ(ToJson(mc), ToJson(*PpoZooPreset("MountainCar-v0")));
  PpoConfig acrobot = *PpoPreset("Acrobot-v1");
  EXPECT_EQ(acrobot.n_epochs, 10);
  acrobot.n_epochs = 4;
  EXPECT_EQ(ToJson(acrobot), ToJson(*PpoZooPreset("Acrobot-v1")));
}

TEST(PpoConfigTest, ValidateNamesFieldAndRange) {
  PpoConfig c;
  c.gamma = 1.5;
  EXPECT_EQ(c.Validate().message(), "gamma = 1.5 is out of range: allowed (0, 1]");
  c = PpoConfig();
  c.batch_size = 1000;
  EXPECT_NE(c.Validate().message().find("batch_size"), std::string::npos);
  c = PpoConfig();
  c.hidden = {};
  EXPECT_NE(c.Validate().message().find("hidden"), std::string::npos);
  c = PpoConfig();
  c.env_id = "Nope-v0";
  EXPECT_NE(c.Validate().message().find("env_id"), std::string::npos);
}

TEST(PpoConfigTest, JsonRoundTripAndOverrides) {
  PpoConfig c = *PpoPreset("Acrobot-v1");
  c.seed = 12345678901234ULL;
  c.hidden = {32, 16};
  PpoConfig back;
  ASSERT_TRUE(ApplyJson(nlohmann::json::parse(ToJson(c).dump()), &back).ok());
  EXPECT_EQ(ToJson(back), ToJson(c));

  PpoConfig o = *PpoPreset("CartPole-v1");
  ASSERT_TRUE(ApplyJson(nlohmann::json{{"n_epochs", 5}, {"learning_rate", 5e-4}}, &o).ok());
  EXPECT_EQ(o.n_epochs, 5);
  EXPECT_EQ(o.learning_rate, 5e-4);
  EXPECT_EQ(o.batch_size, 256);  // untouched

  const PpoConfig before = o;
  absl::Status s = ApplyJson(nlohmann::json{{"n_epoch", 5}}, &o);
  EXPECT_NE(s.message().find("n_epoch: unknown key; known keys: env_id, total_timesteps"),
            std::string::npos);
  s = ApplyJson(nlohmann::json{{"n_epochs", "five"}}, &o);
  EXPECT_EQ(std::string(s.message()), "n_epochs: must be an integer, got \"five\"");
  s = ApplyJson(nlohmann::json{{"num_envs", 1e12}}, &o);
  EXPECT_EQ(std::string(s.message()), "num_envs: must be an integer, got 1000000000000.0");
  s = ApplyJson(nlohmann::json{{"num_envs", 4000000000LL}}, &o);
  EXPECT_EQ(std::string(s.message()),
            "num_envs: must be an integer in -2147483648..2147483647, got 4000000000");
  s = ApplyJson(nlohmann::json{{"seed", -1}}, &o);
  EXPECT_EQ(std::string(s.message()),
            "seed: must be an integer in 0..18446744073709551615, got -1");
  s = ApplyJson(nlohmann::json{{"gamma", "x"}}, &o);
  EXPECT_EQ(std::string(s.message()), "gamma: must be a number, got \"x\"");
  s = ApplyJson(nlohmann::json{{"hidden", {64, 64.5}}}, &o);
  EXPECT_EQ(std::string(s.message()), "hidden[1]: must be an integer, got 64.5");
  s = ApplyJson(nlohmann::json{{"n_epochs", 3}, {"activation", 1}}, &o);
  EXPECT_EQ(std::string(s.message()), "activation: must be a string, got 1");
  EXPECT_EQ(o, before);  // nothing applied from a rejected object, not even n_epochs
}

TEST(PpoConfigTest, JsonRoundTripGivesAnEqualConfig) {
  for (const char* env : {"CartPole-v1", "MountainCar-v0", "Acrobot-v1"}) {
    PpoConfig c = *PpoPreset(env);
    c.seed = 18446744073709551615ULL;
    c.eval_seed = 1;
    c.total_timesteps = 999999999;
    c.hidden = {3, 1024, 7};
    c.activation = "relu";
    c.threads = 2;
    PpoConfig back;
    ASSERT_TRUE(ApplyJson(nlohmann::json::parse(ToJson(c).dump()), &back).ok());
    EXPECT_EQ(back, c) << env;
  }
}

}  // namespace
}  // namespace xrl::rl
