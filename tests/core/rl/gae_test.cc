#include "core/rl/gae.h"

#include <gtest/gtest.h>

#include <vector>

namespace xrl::rl {
namespace {

// One environment, four steps: step 1 is truncated (bootstraps from V(final obs) = 10), step 2
// terminated (no bootstrap), step 3 is the rollout's last and continues (bootstraps from the last
// value). Computed by hand with gamma = 0.5, lambda = 0.5.
TEST(GaeTest, TruncatedBootstrapsFromFinalValueAndTerminatedDoesNot) {
  const std::vector<double> rewards = {1, 2, 3, 4};
  const std::vector<double> values = {0.5, 1.0, 1.5, 2.0};
  const std::vector<unsigned char> terminated = {0, 0, 1, 0};
  const std::vector<unsigned char> truncated = {0, 1, 0, 0};
  const std::vector<double> final_values = {0, 10, 0, 0};
  const std::vector<double> last_values = {6};
  GaeInputs in{4, 1, rewards, values, terminated, truncated, final_values, last_values, 0.5, 0.5};
  const GaeOutputs out = ComputeGae(in);
  // t=3: delta = 4 + 0.5*6 - 2 = 5;                      A3 = 5
  // t=2: terminated: delta = 3 - 1.5 = 1.5;              A2 = 1.5 (no carry)
  // t=1: truncated: delta = 2 + 0.5*10 - 1 = 6;          A1 = 6 (no carry)
  // t=0: delta = 1 + 0.5*1.0 - 0.5 = 1;                  A0 = 1 + 0.25*6 = 2.5
  EXPECT_DOUBLE_EQ(out.advantages[3], 5.0);
  EXPECT_DOUBLE_EQ(out.advantages[2], 1.5);
  EXPECT_DOUBLE_EQ(out.advantages[1], 6.0);
  EXPECT_DOUBLE_EQ(out.advantages[0], 2.5);
  for (int t = 0; t < 4; ++t) EXPECT_DOUBLE_EQ(out.returns[t], out.advantages[t] + values[t]);
}

TEST(GaeTest, TerminatedAndTruncatedTogetherDoesNotBootstrap) {
  const std::vector<double> rewards = {1}, values = {0}, final_values = {100}, last = {100};
  const std::vector<unsigned char> both = {1};
  GaeInputs in{1, 1, rewards, values, both, both, final_values, last, 0.9, 0.9};
  EXPECT_DOUBLE_EQ(ComputeGae(in).advantages[0], 1.0);
}

// With lambda = 1 and no episode ends, advantages are discounted reward-to-go plus the bootstrap
// minus the value; environments are independent (interleaved layout [t * N + e]).
TEST(GaeTest, LambdaOneIsMonteCarloPerEnvironment) {
  const std::vector<double> rewards = {1, 10, 1, 10, 1, 10};  // env 0 gets 1s, env 1 gets 10s
  const std::vector<double> values(6, 0.0), final_values(6, 0.0), last = {0, 2};
  const std::vector<unsigned char> none(6, 0);
  GaeInputs in{3, 2, rewards, values, none, none, final_values, last, 0.5, 1.0};
  const GaeOutputs out = ComputeGae(in);
  EXPECT_DOUBLE_EQ(out.advantages[0], 1 + 0.5 + 0.25);
  EXPECT_DOUBLE_EQ(out.advantages[1], 10 + 5 + 2.5 + 0.125 * 2);
}

}  // namespace
}  // namespace xrl::rl
