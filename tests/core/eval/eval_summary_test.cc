#include "core/eval/eval_summary.h"

#include <gtest/gtest.h>

#include "core/envs/registry.h"

namespace xrl::eval {
namespace {

EvalResult WithReturns(std::vector<double> returns) {
  EvalResult r;
  r.returns = std::move(returns);
  return r;
}

TEST(EvalSummaryTest, FiguresAreComputedFromTheReturns) {
  EvalResult r = WithReturns({500.0, 450.0, 490.0, 480.0});
  Summarize(**envs::FindEnv("CartPole-v1"), &r);
  EXPECT_EQ(r.mean, 480.0);
  EXPECT_EQ(r.std, std::sqrt((400.0 + 900.0 + 100.0 + 0.0) / 4.0));
  EXPECT_EQ(r.min, 450.0);
  EXPECT_EQ(r.max, 500.0);
  EXPECT_EQ(r.reward_threshold, 475.0);
  EXPECT_TRUE(r.solved);
}

// Issue 24: the discrete Evaluate compared the mean with reward_threshold even when the
// environment registers none (it read EnvSpec::reward_threshold, 0 by default, and said "solved"
// for any non-negative mean); EvaluateContinuous checked has_reward_threshold. Both now summarise
// here. A discrete spec without a threshold (every registered discrete environment has one, so a
// copy of CartPole-v1's spec stands in for users' own environments):
TEST(EvalSummaryTest, NoRegisteredThresholdMeansNotSolvedForEitherKind) {
  envs::EnvSpec discrete = **envs::FindEnv("CartPole-v1");
  discrete.has_reward_threshold = false;
  discrete.reward_threshold = 0.0;
  EvalResult r = WithReturns({12.0, 30.0});
  Summarize(discrete, &r);
  EXPECT_EQ(r.mean, 21.0);
  EXPECT_EQ(r.reward_threshold, 0.0);
  EXPECT_FALSE(r.solved);
  EvalResult p = WithReturns({-150.0, -130.0});
  Summarize(**envs::FindEnv("Pendulum-v1"), &p);
  EXPECT_EQ(p.reward_threshold, 0.0);
  EXPECT_FALSE(p.solved);
}

}  // namespace
}  // namespace xrl::eval
