#include "client/ppo_config_help.h"

#include <gtest/gtest.h>

#include <string>

namespace xrl::client {
namespace {

TEST(PpoConfigHelpTest, RangesComeFromValidate) {
  EXPECT_EQ(PpoKeyRange("num_envs"), "1..1024");
  EXPECT_EQ(PpoKeyRange("n_steps"), "1..100000");
  EXPECT_EQ(PpoKeyRange("batch_size"), "1..num_envs*n_steps");
  EXPECT_EQ(PpoKeyRange("gamma"), "(0, 1]");
  EXPECT_EQ(PpoKeyRange("threads"), "1 or 2");
  EXPECT_EQ(PpoKeyRange("activation"), "tanh, relu");
  EXPECT_EQ(PpoKeyRange("hidden"), "number of layers 1..4, layer width 1..1024");
  EXPECT_EQ(PpoKeyRange("linear_lr"), "true or false");
  EXPECT_EQ(PpoKeyRange("log_std_init"), "[-20, 2]");
  EXPECT_EQ(PpoKeyRange("eval_seed"), "any");
  EXPECT_EQ(PpoKeyRange("nsteps"), "");
}

TEST(PpoConfigHelpTest, TableListsEveryOverrideKeyWithEachPresetsValue) {
  const std::string help = PpoConfigKeysHelp();
  for (const char* key : {"num_envs", "n_steps", "clip_obs", "eval_seed", "log_std_init",
                          "ortho_init", "CartPole-v1", "MountainCar-v0", "Pendulum-v1"}) {
    EXPECT_NE(help.find(key), std::string::npos) << key << "\n" << help;
  }
  // CartPole-v1's n_steps is 32, Acrobot-v1's 256 (the presets).
  const size_t row = help.find("\nn_steps ");
  ASSERT_NE(row, std::string::npos) << help;
  const std::string line = help.substr(row + 1, help.find('\n', row + 1) - row - 1);
  EXPECT_NE(line.find(" 32 "), std::string::npos) << line;
  EXPECT_NE(line.find(" 256 "), std::string::npos) << line;
}

}  // namespace
}  // namespace xrl::client
