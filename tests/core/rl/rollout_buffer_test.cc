// RolloutBuffer: sizes and the advantages it hands to GAE.
#include "core/rl/rollout_buffer.h"

#include <gtest/gtest.h>

#include <vector>

namespace xrl::rl {
namespace {

TEST(RolloutBufferTest, SizesFollowStepsTimesEnvironments) {
  const RolloutBuffer r(4, 3, 2);
  EXPECT_EQ(r.size(), 6);
  EXPECT_EQ(r.obs.rows(), 4);
  EXPECT_EQ(r.obs.cols(), 6);
  EXPECT_EQ(r.log_probs.size(), 6u);
  EXPECT_EQ(r.final_values.size(), 6u);
}

TEST(RolloutBufferTest, AdvantagesAreGaeOverTheStoredStepsWithBootstrapsAndEnds) {
  // 2 steps x 2 environments: env 0 is truncated at step 0 (bootstraps from its final value),
  // env 1 terminates at step 1. By hand with gamma 0.5, lambda 1:
  //   t=1: e0: delta = 1 + 0.5*10 - 2 = 4 -> A = 4;  e1: terminal, delta = 3 - 4 = -1 -> A = -1
  //   t=0: e0: truncated, delta = 1 + 0.5*8 - 1 = 4, no recursion -> A = 4
  //        e1: delta = 2 + 0.5*4 - 3 = 1, A = 1 + 0.5*(-1) = 0.5
  RolloutBuffer r(1, 2, 2);
  r.rewards = {1, 2, 1, 3};
  r.values = {1, 3, 2, 4};
  r.terminated = {0, 0, 0, 1};
  r.truncated = {1, 0, 0, 0};
  r.final_values = {8, 0, 0, 0};
  const std::vector<double> last = {10, 99};
  const GaeOutputs g = r.Advantages(last, 0.5, 1.0);
  EXPECT_EQ(g.advantages, (std::vector<double>{4, 0.5, 4, -1}));
  EXPECT_EQ(g.returns, (std::vector<double>{5, 3.5, 6, 3}));
}

}  // namespace
}  // namespace xrl::rl
