#include "core/eval/evaluate.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/envs/registry.h"
#include "tests/fake_policies.h"

namespace xrl::eval {
namespace {

using xrl::testing::CartPolePdPolicy;
using xrl::testing::ConstantPolicy;

TEST(EvaluateTest, SummariesMatchPerEpisodeReturns) {
  auto result = Evaluate(CartPolePdPolicy(), {10, 1020});
  ASSERT_TRUE(result.ok());
  ASSERT_EQ(result->returns.size(), 10u);
  double mean = 0;
  for (double r : result->returns) mean += r / 10;
  EXPECT_DOUBLE_EQ(result->mean, mean);
  double var = 0;
  for (double r : result->returns) var += (r - mean) * (r - mean) / 10;
  EXPECT_NEAR(result->std, std::sqrt(var), 1e-12);
  EXPECT_EQ(result->reward_threshold, 475.0);
  // The golden episodes 20-22 (seeds 1020-1022) with this controller last the full 500 steps.
  EXPECT_EQ(result->returns[0], 500.0);
  EXPECT_EQ(result->lengths[2], 500);
}

TEST(EvaluateTest, EpisodeIUsesSeedPlusI) {
  auto a = Evaluate(CartPolePdPolicy(), {5, 7});
  auto b = Evaluate(CartPolePdPolicy(), {3, 9});
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->returns[2], b->returns[0]);
  EXPECT_EQ(a->returns[4], b->returns[2]);
}

TEST(EvaluateTest, DoingNothingInMountainCarIsNotSolved) {
  auto result = Evaluate(ConstantPolicy("MountainCar-v0", 2, 3, 1), {3, 0});
  ASSERT_TRUE(result.ok());
  EXPECT_EQ(result->mean, -200.0);
  EXPECT_EQ(result->min, -200.0);
  EXPECT_FALSE(result->solved);
}

TEST(EvaluateTest, BadInputsAreErrors) {
  EXPECT_EQ(Evaluate(CartPolePdPolicy(), {0, 0}).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(Evaluate(ConstantPolicy("MountainCar-v0", 2, 3, 3), {1, 0}).status().code(),
            absl::StatusCode::kInvalidArgument);
  util::CancelToken cancel;
  cancel.Cancel();
  EXPECT_EQ(Evaluate(CartPolePdPolicy(), {5, 0}, &cancel).status().code(),
            absl::StatusCode::kCancelled);
}

}  // namespace
}  // namespace xrl::eval
