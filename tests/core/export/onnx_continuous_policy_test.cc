#include "core/export/onnx_continuous_policy.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <onnx/onnx_pb.h>

#include <cmath>
#include <string>
#include <vector>

#include "core/envs/registry.h"
#include "core/explain/decision_explanation.h"
#include "core/export/saved_policy.h"
#include "core/random/pcg64.h"
#include "tests/core/export/onnx_model_builder.h"

namespace xrl::exports {
namespace {

using ::testing::HasSubstr;

const envs::EnvSpec& Pendulum() { return **envs::FindEnv("Pendulum-v1"); }

std::vector<float> Weights(int n, uint64_t seed, double scale) {
  random::Pcg64 rng(seed);
  std::vector<float> w(static_cast<size_t>(n));
  for (float& v : w) v = static_cast<float>(scale * (2.0 * rng.NextDouble() - 1.0));
  return w;
}

// What Stable-Baselines3's continuous export computes, smaller: obs [N, 3] -> Gemm(W1 [3, 8]) ->
// Tanh -> Gemm(W2 [8, 1]) -> "mean" (the first output, unclipped: large weights take it past
// Pendulum's [-2, 2]); a value head "values" (Gemm); and "log_prob", the Gaussian log-density of
// the mean summed over the action (Sub, Pow, Div, Neg, Sub, ReduceSum), as SB3's third output.
struct PendulumMlp {
  std::vector<float> w1 = Weights(24, 1, 1.0), b1 = Weights(8, 2, 0.5), w2 = Weights(8, 3, 4.0),
                     b2 = Weights(1, 4, 0.5), wv = Weights(3, 5, 1.0);
  ModelBuilder Build() const {
    ModelBuilder b(13);
    b.Input("obs", {-1, 3});
    b.Init("w1", {3, 8}, w1);
    b.Init("b1", {8}, b1);
    b.Init("w2", {8, 1}, w2);
    b.Init("b2", {1}, b2);
    b.Init("wv", {3, 1}, wv);
    b.Init("two", {1}, {2.0f});
    b.Init("var2", {1}, {2.0f * 0.36f});
    b.Init("log_norm", {1}, {-0.5f + 0.9189385f});
    b.InitInt("axis1", {1}, {1});
    b.Node("Gemm", {"obs", "w1", "b1"}, "h1");
    b.Node("Tanh", {"h1"}, "a1");
    b.Node("Gemm", {"a1", "w2", "b2"}, "mean");
    b.Node("Gemm", {"obs", "wv"}, "values");
    b.Node("Sub", {"mean", "mean"}, "d");
    b.Node("Pow", {"d", "two"}, "d2");
    b.Node("Div", {"d2", "var2"}, "q");
    b.Node("Neg", {"q"}, "nq");
    b.Node("Sub", {"nq", "log_norm"}, "lp_each");
    ModelBuilder::IntAttr(b.Node("ReduceSum", {"lp_each", "axis1"}, "log_prob"), "keepdims", 0);
    b.Output("mean");
    b.Output("values");
    b.Output("log_prob");
    return b;
  }
  double Mean(const std::vector<float>& x) const {
    double y = b2[0];
    for (int j = 0; j < 8; ++j) {
      double s = b1[j];
      for (int i = 0; i < 3; ++i) s += double{x[i]} * w1[i * 8 + j];
      y += std::tanh(s) * w2[j];
    }
    return y;
  }
};

std::string ErrorOf(const std::string& bytes, OnnxPolicyOptions options = {},
                    const envs::EnvSpec& env = Pendulum()) {
  absl::StatusOr<OnnxContinuousPolicy> p = OnnxContinuousPolicy::FromBytes(bytes, env, options);
  EXPECT_FALSE(p.ok());
  if (p.ok()) return "";
  EXPECT_EQ(p.status().code(), absl::StatusCode::kInvalidArgument);
  return std::string(p.status().message());
}

TEST(OnnxContinuousPolicyTest, ActsWithTheMeanClippedToTheActionBox) {
  const PendulumMlp mlp;
  absl::StatusOr<OnnxContinuousPolicy> p =
      OnnxContinuousPolicy::FromBytes(mlp.Build().Bytes(), Pendulum(), {});
  ASSERT_TRUE(p.ok()) << p.status();
  EXPECT_EQ(p->output(), "mean");
  EXPECT_EQ(p->output_kind(), OnnxOutputKind::kAction);
  EXPECT_EQ(p->obs_dim(), 3);
  EXPECT_EQ(p->action_dim(), 1);
  EXPECT_FALSE(p->StateValue(std::vector<float>(3)).has_value());
  random::Pcg64 rng(9);
  int clipped = 0, inside = 0;
  for (int k = 0; k < 2000; ++k) {
    std::vector<float> x(3);
    for (float& v : x) v = static_cast<float>(3.0 * (2.0 * rng.NextDouble() - 1.0));
    const double want = mlp.Mean(x);
    ASSERT_NEAR(p->Evaluate(x)[0], want, 1e-5 * std::max(1.0, std::abs(want)));
    std::vector<float> a(1);
    p->Act(x, a);
    if (std::abs(want) > 2.0 + 1e-4) {
      EXPECT_EQ(a[0], want > 0 ? 2.0f : -2.0f);
      ++clipped;
    } else {
      EXPECT_NEAR(a[0], want, 1e-5 * std::max(1.0, std::abs(want)));
      ++inside;
    }
  }
  // Both sides of the bounds are exercised.
  EXPECT_GT(clipped, 100);
  EXPECT_GT(inside, 100);
}

TEST(OnnxContinuousPolicyTest, TheLogProbabilityOutputIsRefusedUnlessNamedAnAction) {
  const std::string bytes = PendulumMlp().Build().Bytes();
  const std::string e = ErrorOf(bytes, {.output = "log_prob"});
  EXPECT_THAT(e, HasSubstr("output 'log_prob' (action): is computed through a ReduceSum"));
  EXPECT_THAT(e, HasSubstr("the graph's outputs: mean, values, log_prob"));
  // Asked for explicitly, it is read as the action (the log-density at the mean is constant).
  absl::StatusOr<OnnxContinuousPolicy> p = OnnxContinuousPolicy::FromBytes(
      bytes, Pendulum(), {.output = "log_prob", .output_kind = OnnxOutputKind::kAction});
  ASSERT_TRUE(p.ok()) << p.status();
  EXPECT_NEAR(p->Evaluate(std::vector<float>{0.1f, 0.2f, 0.3f})[0], 0.5 - 0.9189385, 1e-6);
  // The value head has the action's width: it cannot be told apart, and is read as named.
  EXPECT_TRUE(OnnxContinuousPolicy::FromBytes(bytes, Pendulum(), {.output = "values"}).ok());
}

TEST(OnnxContinuousPolicyTest, RefusesDiscreteKindsWidthsAndEnvironments) {
  const std::string bytes = PendulumMlp().Build().Bytes();
  EXPECT_THAT(ErrorOf(bytes, {.output_kind = OnnxOutputKind::kLogits}),
              HasSubstr("output_kind = 'logits': Pendulum-v1 has continuous actions"));
  EXPECT_THAT(ErrorOf(bytes, {}, **envs::FindEnv("MountainCarContinuous-v0")),
              HasSubstr("width 3"));
  EXPECT_THAT(ErrorOf(bytes, {}, **envs::FindEnv("CartPole-v1")), HasSubstr("discrete actions"));
  ModelBuilder wide;
  wide.Input("obs", {-1, 3});
  wide.Init("w", {3, 2}, Weights(6, 1, 1.0));
  wide.Node("MatMul", {"obs", "w"}, "y");
  wide.Output("y");
  EXPECT_THAT(ErrorOf(wide.Bytes()),
              HasSubstr("output 'y' (action): holds 2 values per observation; Pendulum-v1's "
                        "actions have 1 components"));
  ModelBuilder index;
  index.Input("obs", {-1, 3});
  ModelBuilder::IntAttr(index.Node("ArgMax", {"obs"}, "i"), "axis", 1);
  index.Output("i", onnx::TensorProto::INT64);
  EXPECT_THAT(ErrorOf(index.Bytes()), HasSubstr("is INT64; a continuous action is FLOAT"));
  VecNormalize narrow{.mean = {0, 0}, .var = {1, 1}};
  EXPECT_THAT(ErrorOf(bytes, {.obs_norm = narrow}), HasSubstr("obs_norm.mean"));
}

TEST(OnnxContinuousPolicyTest, ANanOutputBecomesTheBoxMidpoint) {
  // log(w . obs): NaN where the dot product is negative.
  ModelBuilder b;
  b.Input("obs", {-1, 3});
  b.Init("w", {3, 1}, {1.0f, 0.0f, 0.0f});
  b.Node("MatMul", {"obs", "w"}, "s");
  b.Node("Log", {"s"}, "action");
  b.Output("action");
  absl::StatusOr<OnnxContinuousPolicy> p =
      OnnxContinuousPolicy::FromBytes(b.Bytes(), Pendulum(), {});
  ASSERT_TRUE(p.ok()) << p.status();
  std::vector<float> a(1);
  p->Act(std::vector<float>{-1.0f, 0.0f, 0.0f}, a);
  EXPECT_EQ(a[0], 0.0f);
  p->Act(std::vector<float>{1.0f, 0.0f, 0.0f}, a);
  EXPECT_EQ(a[0], 0.0f);  // log 1
  p->Act(std::vector<float>{100.0f, 0.0f, 0.0f}, a);
  EXPECT_EQ(a[0], 2.0f);  // log 100 = 4.6, clipped
}

TEST(OnnxContinuousPolicyTest, JsonRoundTripKeepsTheActionKind) {
  const PendulumMlp mlp;
  const VecNormalize norm{.mean = {0.1, -0.2, 0.3}, .var = {0.5, 2.0, 1.5}, .clip_obs = 5.0};
  absl::StatusOr<OnnxContinuousPolicy> p =
      OnnxContinuousPolicy::FromBytes(mlp.Build().Bytes(), Pendulum(), {.obs_norm = norm});
  ASSERT_TRUE(p.ok()) << p.status();
  const nlohmann::json j = p->ToJson();
  EXPECT_EQ(j["format"], "xrl.onnx_teacher");
  EXPECT_EQ(j["output_kind"], "action");
  absl::StatusOr<std::unique_ptr<rl::ContinuousPolicy>> back = SavedPolicyFromJson<rl::Box>(j);
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ((*back)->env_id(), "Pendulum-v1");
  random::Pcg64 rng(3);
  for (int k = 0; k < 200; ++k) {
    std::vector<float> x(3);
    for (float& v : x) v = static_cast<float>(2.0 * rng.NextDouble() - 1.0);
    std::vector<float> a(1), b(1);
    p->Act(x, a);
    (*back)->Act(x, b);
    EXPECT_EQ(a[0], b[0]);
  }
  // The discrete loader says which kind it found.
  EXPECT_THAT(std::string(SavedPolicyFromJson(j).status().message()),
              HasSubstr("Pendulum-v1 has continuous actions"));
}

TEST(OnnxContinuousPolicyTest, ExplanationsCarryTheActionsSensitivities) {
  // action = 0.5 x0 - 0.25 x2 + 1.5: inside the box near 0, clipped at 2 far from it.
  ModelBuilder b;
  b.Input("obs", {-1, 3});
  b.Init("w", {3, 1}, {0.5f, 0.0f, -0.25f});
  b.Init("c", {1}, {1.5f});
  b.Node("Gemm", {"obs", "w", "c"}, "action");
  b.Output("action");
  absl::StatusOr<OnnxContinuousPolicy> p =
      OnnxContinuousPolicy::FromBytes(b.Bytes(), Pendulum(), {});
  ASSERT_TRUE(p.ok()) << p.status();
  absl::StatusOr<explain::ContinuousDecisionExplanation> e =
      explain::ExplainDecision(*p, std::vector<float>{0.2f, 0.3f, -0.4f});
  ASSERT_TRUE(e.ok()) << e.status();
  EXPECT_FALSE(e->value.has_value());
  ASSERT_EQ(e->sensitivity.size(), 3u);
  ASSERT_EQ(e->sensitivity[0].d_action.size(), 1u);
  EXPECT_NEAR(e->sensitivity[0].d_action[0], 0.5, 1e-3);
  EXPECT_FALSE(e->sensitivity[0].below_resolution);
  EXPECT_EQ(e->sensitivity[1].d_action[0], 0.0);
  EXPECT_TRUE(e->sensitivity[1].below_resolution);
  EXPECT_NEAR(e->sensitivity[2].d_action[0], -0.25, 1e-3);
  EXPECT_GT(e->sensitivity[0].resolution, 0.0);
  EXPECT_LT(e->sensitivity[0].resolution, 1e-2);
  // Held at the bound by clipping, the action does not move.
  absl::StatusOr<explain::ContinuousDecisionExplanation> far =
      explain::ExplainDecision(*p, std::vector<float>{3.0f, 0.0f, 0.0f});
  ASSERT_TRUE(far.ok()) << far.status();
  EXPECT_EQ(far->action[0], 2.0);
  EXPECT_EQ(far->sensitivity[0].d_action[0], 0.0);
}

}  // namespace
}  // namespace xrl::exports
