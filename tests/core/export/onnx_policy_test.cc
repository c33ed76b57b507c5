#include "core/export/onnx_policy.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <onnx/onnx_pb.h>

#include <cmath>
#include <string>
#include <vector>

#include "core/envs/registry.h"
#include "core/export/saved_policy.h"
#include "core/random/pcg64.h"
#include "tests/core/export/onnx_model_builder.h"

namespace xrl::exports {
namespace {

using ::testing::HasSubstr;

const envs::EnvSpec& CartPole() { return **envs::FindEnv("CartPole-v1"); }
const envs::EnvSpec& Acrobot() { return **envs::FindEnv("Acrobot-v1"); }

// Deterministic weights in [-1, 1).
std::vector<float> Weights(int n, uint64_t seed) {
  random::Pcg64 rng(seed);
  std::vector<float> w(static_cast<size_t>(n));
  for (float& v : w) v = static_cast<float>(2.0 * rng.NextDouble() - 1.0);
  return w;
}

// obs [N, 4] -> Gemm(W1 [4, 8], b1) -> Tanh -> Gemm(W2 [8, 2], b2) -> "logits" (what SB3 writes
// for a CartPole MLP, smaller).
struct CartPoleMlp {
  std::vector<float> w1 = Weights(32, 1), b1 = Weights(8, 2), w2 = Weights(16, 3),
                     b2 = Weights(2, 4);
  ModelBuilder Build() const {
    ModelBuilder b;
    b.Input("obs", {-1, 4});
    b.Init("w1", {4, 8}, w1);
    b.Init("b1", {8}, b1);
    b.Init("w2", {8, 2}, w2);
    b.Init("b2", {2}, b2);
    b.Node("Gemm", {"obs", "w1", "b1"}, "h1");
    b.Node("Tanh", {"h1"}, "a1");
    b.Node("Gemm", {"a1", "w2", "b2"}, "logits");
    b.Output("logits");
    return b;
  }
  // The same network in double.
  std::vector<double> Logits(const std::vector<float>& x) const {
    std::vector<double> h(8), y(2);
    for (int j = 0; j < 8; ++j) {
      double s = b1[j];
      for (int i = 0; i < 4; ++i) s += double{x[i]} * w1[i * 8 + j];
      h[j] = std::tanh(s);
    }
    for (int j = 0; j < 2; ++j) {
      double s = b2[j];
      for (int i = 0; i < 8; ++i) s += h[i] * w2[i * 2 + j];
      y[j] = s;
    }
    return y;
  }
};

std::vector<float> RandomObs(random::Pcg64& rng, int dim, double scale) {
  std::vector<float> x(static_cast<size_t>(dim));
  for (float& v : x) v = static_cast<float>(scale * (2.0 * rng.NextDouble() - 1.0));
  return x;
}

TEST(OnnxPolicyTest, GemmTanhMlpMatchesADoubleForwardPass) {
  const CartPoleMlp mlp;
  absl::StatusOr<OnnxPolicy> p = OnnxPolicy::FromBytes(mlp.Build().Bytes(), CartPole(), {});
  ASSERT_TRUE(p.ok()) << p.status();
  EXPECT_EQ(p->output(), "logits");
  EXPECT_EQ(p->output_kind(), OnnxOutputKind::kLogits);
  EXPECT_EQ(p->obs_dim(), 4);
  EXPECT_EQ(p->num_actions(), 2);
  EXPECT_FALSE(p->StateValue(std::vector<float>(4)).has_value());
  random::Pcg64 rng(7);
  int decided = 0;
  for (int k = 0; k < 2000; ++k) {
    const std::vector<float> x = RandomObs(rng, 4, 2.0);
    const std::vector<double> want = mlp.Logits(x);
    const std::vector<float> got = p->Evaluate(x);
    ASSERT_EQ(got.size(), 2u);
    EXPECT_NEAR(got[0], want[0], 1e-5);
    EXPECT_NEAR(got[1], want[1], 1e-5);
    if (std::abs(want[0] - want[1]) > 1e-4) {
      EXPECT_EQ(p->Act(x), want[1] > want[0] ? 1 : 0);
      ++decided;
    }
    std::vector<double> probs(2);
    p->ActionProbabilities(x, probs);
    EXPECT_NEAR(probs[1], 1.0 / (1.0 + std::exp(want[0] - want[1])), 1e-5);
  }
  EXPECT_GT(decided, 1900);
}

TEST(OnnxPolicyTest, MatMulAddReluSoftmaxIsReadAsProbabilities) {
  ModelBuilder b;
  b.Input("x", {-1, 6});
  b.Init("w", {6, 3}, Weights(18, 11));
  b.Init("bias", {3}, Weights(3, 12));
  b.Node("MatMul", {"x", "w"}, "m");
  b.Node("Add", {"m", "bias"}, "z");
  b.Node("Relu", {"z"}, "r");
  b.Node("Softmax", {"r"}, "out");
  b.Output("out");
  absl::StatusOr<OnnxPolicy> p = OnnxPolicy::FromBytes(b.Bytes(), Acrobot(), {});
  ASSERT_TRUE(p.ok()) << p.status();
  EXPECT_EQ(p->output_kind(), OnnxOutputKind::kProbabilities);
  random::Pcg64 rng(3);
  const std::vector<float> x = RandomObs(rng, 6, 1.0);
  std::vector<double> probs(3);
  p->ActionProbabilities(x, probs);
  EXPECT_NEAR(probs[0] + probs[1] + probs[2], 1.0, 1e-6);
  const std::vector<float> y = p->Evaluate(x);
  EXPECT_FLOAT_EQ(static_cast<float>(probs[2]), y[2]);
}

TEST(OnnxPolicyTest, ArgMaxOutputIsReadThroughItsScoresOrAsTheAction) {
  // logits = obs[:, 2:4] via a selection matrix; ArgMax over axis 1.
  ModelBuilder b;
  b.Input("obs", {-1, 4});
  b.Init("sel", {4, 2}, {0, 0, 0, 0, 1, 0, 0, 1});
  b.Node("MatMul", {"obs", "sel"}, "logits");
  ModelBuilder::IntAttr(b.Node("ArgMax", {"logits"}, "actions"), "axis", 1);
  b.Output("actions", onnx::TensorProto::INT64);
  absl::StatusOr<OnnxPolicy> scores = OnnxPolicy::FromBytes(b.Bytes(), CartPole(), {});
  ASSERT_TRUE(scores.ok()) << scores.status();
  EXPECT_EQ(scores->output_kind(), OnnxOutputKind::kLogits);
  EXPECT_EQ(scores->Evaluate(std::vector<float>{0, 0, -0.5f, 0.25f}),
            (std::vector<float>{-0.5f, 0.25f}));
  EXPECT_EQ(scores->Act(std::vector<float>{0, 0, 0.5f, 0.25f}), 0);
  absl::StatusOr<OnnxPolicy> p =
      OnnxPolicy::FromBytes(b.Bytes(), CartPole(), {.output_kind = OnnxOutputKind::kAction});
  ASSERT_TRUE(p.ok()) << p.status();
  EXPECT_EQ(p->output_kind(), OnnxOutputKind::kAction);
  EXPECT_EQ(p->Act(std::vector<float>{0, 0, 0.5f, 0.25f}), 0);
  EXPECT_EQ(p->Act(std::vector<float>{0, 0, -0.5f, 0.25f}), 1);
  std::vector<double> probs(2);
  p->ActionProbabilities(std::vector<float>{0, 0, -0.5f, 0.25f}, probs);
  EXPECT_EQ(probs[1], 1.0);
}

TEST(OnnxPolicyTest, ChosenOutputAmongSeveral) {
  ModelBuilder b;
  b.Input("obs", {-1, 4});
  b.Init("sel", {4, 2}, {1, 0, 0, 1, 0, 0, 0, 0});
  b.Init("value_w", {4, 1}, {1, 1, 1, 1});
  b.Node("MatMul", {"obs", "value_w"}, "value");
  b.Node("MatMul", {"obs", "sel"}, "action_logits");
  b.Output("value");
  b.Output("action_logits");
  // The first output (a value: one float from a MatMul) is no action index: refused by default,
  // naming the outputs, and read as one only when asked.
  absl::StatusOr<OnnxPolicy> first = OnnxPolicy::FromBytes(b.Bytes(), CartPole(), {});
  ASSERT_FALSE(first.ok());
  EXPECT_THAT(std::string(first.status().message()),
              HasSubstr("computed by a MatMul (a linear head: a value or a score)"));
  EXPECT_THAT(std::string(first.status().message()),
              HasSubstr("the graph's outputs: value, action_logits"));
  first = OnnxPolicy::FromBytes(b.Bytes(), CartPole(), {.output_kind = OnnxOutputKind::kAction});
  ASSERT_TRUE(first.ok()) << first.status();
  EXPECT_EQ(first->output_kind(), OnnxOutputKind::kAction);
  absl::StatusOr<OnnxPolicy> p =
      OnnxPolicy::FromBytes(b.Bytes(), CartPole(), {.output = "action_logits"});
  ASSERT_TRUE(p.ok()) << p.status();
  EXPECT_EQ(p->output_kind(), OnnxOutputKind::kLogits);
  EXPECT_EQ(p->Act(std::vector<float>{0.1f, 0.2f, 9, 9}), 1);
  absl::StatusOr<OnnxPolicy> wrong = OnnxPolicy::FromBytes(
      b.Bytes(), CartPole(), {.output = "value", .output_kind = OnnxOutputKind::kLogits});
  ASSERT_FALSE(wrong.ok());
  EXPECT_THAT(std::string(wrong.status().message()), HasSubstr("output 'value' (logits)"));
  EXPECT_THAT(std::string(wrong.status().message()), HasSubstr("2 actions"));
  absl::StatusOr<OnnxPolicy> missing =
      OnnxPolicy::FromBytes(b.Bytes(), CartPole(), {.output = "pi"});
  ASSERT_FALSE(missing.ok());
  EXPECT_THAT(std::string(missing.status().message()),
              HasSubstr("output 'pi' is not a graph output"));
}

TEST(OnnxPolicyTest, ShapeOpsAndBroadcastingAgreeWithAHandComputation) {
  // obs [N,4] -> Flatten -> Reshape [1,2,2] -> Reshape [-1, 4] -> Sub mean -> Div scale ->
  // Mul 2 -> Clip(-1, 1) -> Concat with Sigmoid(obs) -> Gemm(transB) -> Identity.
  ModelBuilder b;
  b.Input("obs", {-1, 4});
  b.InitInt("s3", {3}, {1, 2, 2});
  b.InitInt("s2", {2}, {-1, 4});
  b.Init("mean", {4}, {1, 2, 3, 4});
  b.Init("scale", {1, 4}, {2, 2, 4, 4});
  b.Init("two", {}, {2});
  b.Init("lo", {}, {-1});
  b.Init("hi", {}, {1});
  b.Init("w", {2, 8}, {1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1});
  b.Node("Flatten", {"obs"}, "f");
  b.Node("Reshape", {"f", "s3"}, "r3");
  b.Node("Reshape", {"r3", "s2"}, "r2");
  b.Node("Sub", {"r2", "mean"}, "c");
  b.Node("Div", {"c", "scale"}, "d");
  b.Node("Mul", {"d", "two"}, "m");
  b.Node("Clip", {"m", "lo", "hi"}, "cl");
  b.Node("Sigmoid", {"obs"}, "sg");
  ModelBuilder::IntAttr(b.Node("Concat", {"cl", "sg"}, "cat"), "axis", 1);
  ModelBuilder::IntAttr(b.Node("Gemm", {"cat", "w"}, "g"), "transB", 1);
  b.Node("Identity", {"g"}, "logits");
  b.Output("logits");
  absl::StatusOr<OnnxPolicy> p = OnnxPolicy::FromBytes(b.Bytes(), CartPole(), {});
  ASSERT_TRUE(p.ok()) << p.status();
  const std::vector<float> x = {1.5f, 0, 0, 1};
  const std::vector<float> y = p->Evaluate(x);
  ASSERT_EQ(y.size(), 2u);
  EXPECT_FLOAT_EQ(y[0], 0.5f);                             // clip(2 * (1.5 - 1) / 2)
  EXPECT_FLOAT_EQ(y[1], 1.0f / (1.0f + std::exp(-1.0f)));  // sigmoid(obs[3])
}

TEST(OnnxPolicyTest, LegacySoftmaxOpsetUsesAxisOne) {
  ModelBuilder b(/*opset=*/11);
  b.Input("obs", {-1, 4});
  b.Init("sel", {4, 2}, {1, 0, 0, 1, 0, 0, 0, 0});
  b.Node("MatMul", {"obs", "sel"}, "z");
  b.Node("LogSoftmax", {"z"}, "log_probs");
  b.Output("log_probs");
  absl::StatusOr<OnnxPolicy> p = OnnxPolicy::FromBytes(b.Bytes(), CartPole(), {});
  ASSERT_TRUE(p.ok()) << p.status();
  EXPECT_EQ(p->output_kind(), OnnxOutputKind::kLogits);
  const std::vector<float> y = p->Evaluate(std::vector<float>{0, 1, 0, 0});
  EXPECT_NEAR(y[1], -std::log1p(std::exp(-1.0)), 1e-6);
  std::vector<double> probs(2);
  p->ActionProbabilities(std::vector<float>{0, 1, 0, 0}, probs);
  EXPECT_NEAR(probs[1], 1.0 / (1.0 + std::exp(-1.0)), 1e-6);
}

TEST(OnnxPolicyTest, ObservationNormaliserRunsBeforeTheGraph) {
  // logits = [0, obs[0]]: action 1 iff the normalised obs[0] > 0.
  ModelBuilder b;
  b.Input("obs", {-1, 4});
  b.Init("sel", {4, 2}, {0, 1, 0, 0, 0, 0, 0, 0});
  b.Node("MatMul", {"obs", "sel"}, "logits");
  b.Output("logits");
  VecNormalize norm{.mean = {1, 0, 0, 0}, .var = {4, 1, 1, 1}, .clip_obs = 0.25};
  absl::StatusOr<OnnxPolicy> p = OnnxPolicy::FromBytes(b.Bytes(), CartPole(), {.obs_norm = norm});
  ASSERT_TRUE(p.ok()) << p.status();
  EXPECT_EQ(p->Act(std::vector<float>{0.5f, 0, 0, 0}), 0);  // (0.5 - 1) / 2 < 0
  EXPECT_EQ(p->Act(std::vector<float>{1.5f, 0, 0, 0}), 1);
  EXPECT_FLOAT_EQ(p->Evaluate(std::vector<float>{9, 0, 0, 0})[1], 0.25f);  // clipped

  VecNormalize narrow{.mean = {0, 0}, .var = {1, 1}};
  absl::StatusOr<OnnxPolicy> bad =
      OnnxPolicy::FromBytes(b.Bytes(), CartPole(), {.obs_norm = narrow});
  ASSERT_FALSE(bad.ok());
  EXPECT_THAT(std::string(bad.status().message()), HasSubstr("obs_norm.mean"));
  VecNormalize negative{.mean = {0, 0, 0, 0}, .var = {1, -1, 1, 1}};
  bad = OnnxPolicy::FromBytes(b.Bytes(), CartPole(), {.obs_norm = negative});
  ASSERT_FALSE(bad.ok());
  EXPECT_THAT(std::string(bad.status().message()), HasSubstr("obs_norm.var[1]"));
}

TEST(OnnxPolicyTest, JsonRoundTripGivesTheSameOutputs) {
  const CartPoleMlp mlp;
  VecNormalize norm{
      .mean = {0.1, 0.2, 0.0, -0.1}, .var = {1, 2, 0.5, 3}, .clip_obs = 5, .epsilon = 1e-6};
  absl::StatusOr<OnnxPolicy> p =
      OnnxPolicy::FromBytes(mlp.Build().Bytes(), CartPole(), {.obs_norm = norm});
  ASSERT_TRUE(p.ok()) << p.status();
  const nlohmann::json j = p->ToJson();
  EXPECT_EQ(j["format"], "xrl.onnx_teacher");
  absl::StatusOr<std::unique_ptr<rl::Policy>> back = SavedPolicyFromJson(j);
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ((*back)->env_id(), "CartPole-v1");
  random::Pcg64 rng(5);
  for (int k = 0; k < 500; ++k) {
    const std::vector<float> x = RandomObs(rng, 4, 3.0);
    std::vector<double> a(2), c(2);
    p->ActionProbabilities(x, a);
    (*back)->ActionProbabilities(x, c);
    EXPECT_EQ(a, c);
    EXPECT_EQ(p->Act(x), (*back)->Act(x));
  }
  nlohmann::json broken = j;
  broken["onnx_base64"] = "@@@";
  EXPECT_THAT(std::string(SavedPolicyFromJson(broken).status().message()),
              HasSubstr("onnx_base64"));
  broken = j;
  broken.erase("obs_norm");
  EXPECT_THAT(std::string(SavedPolicyFromJson(broken).status().message()), HasSubstr("obs_norm"));
}

// Malformed models: each error names where the problem is.
std::string ErrorOf(const std::string& bytes, const envs::EnvSpec& env = CartPole()) {
  absl::StatusOr<OnnxPolicy> p = OnnxPolicy::FromBytes(bytes, env, {});
  EXPECT_FALSE(p.ok());
  if (p.ok()) return "";
  EXPECT_EQ(p.status().code(), absl::StatusCode::kInvalidArgument);
  return std::string(p.status().message());
}

TEST(OnnxPolicyTest, RefusesAnUnsupportedOpNamingNodeAndOp) {
  ModelBuilder b = CartPoleMlp().Build();
  b.model().mutable_graph()->mutable_node(1)->set_op_type("Erf");
  const std::string e = ErrorOf(b.Bytes());
  EXPECT_THAT(e, HasSubstr("node 'a1_node' (op Erf)"));
  EXPECT_THAT(e, HasSubstr("not supported; supported ops: Abs, Add"));
}

TEST(OnnxPolicyTest, RefusesAWrongInputWidth) {
  const std::string e = ErrorOf(CartPoleMlp().Build().Bytes(), Acrobot());
  EXPECT_THAT(e, HasSubstr("input 'obs'"));
  EXPECT_THAT(e, HasSubstr("width 4"));
  EXPECT_THAT(e, HasSubstr("6 components"));
}

TEST(OnnxPolicyTest, RefusesANonFloatInput) {
  ModelBuilder b = CartPoleMlp().Build();
  b.model().mutable_graph()->mutable_input(0)->mutable_type()->mutable_tensor_type()->set_elem_type(
      onnx::TensorProto::DOUBLE);
  const std::string e = ErrorOf(b.Bytes());
  EXPECT_THAT(e, HasSubstr("input 'obs'"));
  EXPECT_THAT(e, HasSubstr("DOUBLE"));
}

TEST(OnnxPolicyTest, RefusesAMissingInitializerNamingTheNode) {
  ModelBuilder b = CartPoleMlp().Build();
  b.model().mutable_graph()->mutable_initializer()->DeleteSubrange(2, 1);  // w2
  const std::string e = ErrorOf(b.Bytes());
  EXPECT_THAT(e, HasSubstr("node 'logits_node' (op Gemm)"));
  EXPECT_THAT(e, HasSubstr("input 'w2'"));
}

TEST(OnnxPolicyTest, RefusesACycleNamingANodeOnIt) {
  ModelBuilder b;
  b.Input("obs", {-1, 4});
  b.Node("Add", {"obs", "y"}, "x", "first");
  b.Node("Tanh", {"x"}, "y", "second");
  b.Output("y");
  const std::string e = ErrorOf(b.Bytes());
  EXPECT_THAT(e, HasSubstr("node 'first' (op Add)"));
  EXPECT_THAT(e, HasSubstr("cycle"));
}

TEST(OnnxPolicyTest, RefusesShapeMismatchesNamingNodeAndOp) {
  CartPoleMlp mlp;
  mlp.w2.resize(12);  // [6, 2] declared below instead of [8, 2]
  ModelBuilder b;
  b.Input("obs", {-1, 4});
  b.Init("w1", {4, 8}, mlp.w1);
  b.Init("b1", {8}, mlp.b1);
  b.Init("w2", {6, 2}, mlp.w2);
  b.Node("Gemm", {"obs", "w1", "b1"}, "h1");
  b.Node("Gemm", {"h1", "w2"}, "logits", "head");
  b.Output("logits");
  const std::string e = ErrorOf(b.Bytes());
  EXPECT_THAT(e, HasSubstr("node 'head' (op Gemm)"));
  EXPECT_THAT(e, HasSubstr("inner dimensions 8 and 6"));

  ModelBuilder add;
  add.Input("obs", {-1, 4});
  add.Init("b", {3}, {1, 2, 3});
  add.Node("Add", {"obs", "b"}, "logits", "bias");
  add.Output("logits");
  EXPECT_THAT(ErrorOf(add.Bytes()), HasSubstr("node 'bias' (op Add): shapes [1, 4] and [3]"));
}

TEST(OnnxPolicyTest, RefusesTooManyScoresForTheActions) {
  ModelBuilder b;
  b.Input("obs", {-1, 4});
  b.Init("w", {4, 3}, Weights(12, 9));
  b.Node("MatMul", {"obs", "w"}, "logits");
  b.Output("logits");
  const std::string e = ErrorOf(b.Bytes());
  EXPECT_THAT(e, HasSubstr("output 'logits' (logits): holds 3 values"));
}

TEST(OnnxPolicyTest, RefusesInitializerDataOfTheWrongSizeOrType) {
  ModelBuilder b = CartPoleMlp().Build();
  b.model().mutable_graph()->mutable_initializer(0)->add_float_data(1.0f);
  EXPECT_THAT(ErrorOf(b.Bytes()), HasSubstr("initializer 'w1': has 33 float values"));
  ModelBuilder d = CartPoleMlp().Build();
  d.model().mutable_graph()->mutable_initializer(1)->set_data_type(onnx::TensorProto::DOUBLE);
  EXPECT_THAT(ErrorOf(d.Bytes()), HasSubstr("initializer 'b1': has data type DOUBLE"));
  ModelBuilder huge = CartPoleMlp().Build();
  huge.model().mutable_graph()->mutable_initializer(1)->set_dims(0, int64_t{1} << 40);
  EXPECT_THAT(ErrorOf(huge.Bytes()), HasSubstr("initializer 'b1'"));
}

TEST(OnnxPolicyTest, RefusesTruncatedBytesAndNonOnnx) {
  const std::string bytes = CartPoleMlp().Build().Bytes();
  for (size_t cut : {size_t{0}, size_t{7}, bytes.size() / 2, bytes.size() - 3}) {
    absl::StatusOr<OnnxPolicy> p = OnnxPolicy::FromBytes(bytes.substr(0, cut), CartPole(), {});
    EXPECT_FALSE(p.ok()) << "cut at " << cut;
  }
  EXPECT_THAT(ErrorOf("definitely not a protobuf \xff\xff\xff"), HasSubstr("not an ONNX model"));
}

TEST(OnnxPolicyTest, RefusesAModelOverTheSizeLimitBeforeParsing) {
  const std::string big(static_cast<size_t>(kMaxOnnxPolicyBytes) + 1, '\0');
  EXPECT_THAT(ErrorOf(big), HasSubstr("at most 67108864"));
}

TEST(OnnxPolicyTest, RefusesOtherDomainsAndContinuousEnvironments) {
  ModelBuilder b = CartPoleMlp().Build();
  b.model().mutable_graph()->mutable_node(1)->set_domain("ai.onnx.ml");
  EXPECT_THAT(ErrorOf(b.Bytes()), HasSubstr("node 'a1_node' (op Tanh): domain 'ai.onnx.ml'"));
  EXPECT_THAT(ErrorOf(CartPoleMlp().Build().Bytes(), **envs::FindEnv("Pendulum-v1")),
              HasSubstr("continuous actions"));
}

// Stable-Baselines3's discrete export, smaller: "actions" = ArgMax of the logits (int64, first),
// "values" (a Gemm), and the chosen action's log-probability two ways: SB3's own (LogSoftmax,
// GatherElements at the ArgMax, Squeeze) and a reduction (logits minus ReduceLogSumExp, then
// ReduceMax: the best action's).
ModelBuilder Sb3Discrete(const std::string& log_prob_op) {
  ModelBuilder b = CartPoleMlp().Build();
  b.model().mutable_graph()->clear_output();
  b.Init("wv", {4, 1}, Weights(4, 9));
  b.Node("Gemm", {"obs", "wv"}, "values");
  ModelBuilder::IntAttr(b.Node("ArgMax", {"logits"}, "actions"), "axis", 1);
  if (log_prob_op == "GatherElements") {
    ModelBuilder::IntAttr(b.Node("LogSoftmax", {"logits"}, "lsm"), "axis", 1);
    b.InitInt("one", {1}, {1});
    b.Node("Unsqueeze", {"actions", "one"}, "idx");
    ModelBuilder::IntAttr(b.Node("GatherElements", {"lsm", "idx"}, "g"), "axis", 1);
    b.Node("Squeeze", {"g", "one"}, "lp");
  } else {
    onnx::NodeProto* lse = b.Node("ReduceLogSumExp", {"logits"}, "lse");
    ModelBuilder::IntsAttr(lse, "axes", {1});
    b.Node("Sub", {"logits", "lse"}, "lsm");
    onnx::NodeProto* mx = b.Node("ReduceMax", {"lsm"}, "lp");
    ModelBuilder::IntsAttr(mx, "axes", {1});
    ModelBuilder::IntAttr(mx, "keepdims", 0);
  }
  b.Output("actions", onnx::TensorProto::INT64);
  b.Output("values");
  b.Output("lp");
  return b;
}

TEST(OnnxPolicyTest, Sb3DiscreteOutputsAreReadOrRefusedClearly) {
  const std::string bytes = Sb3Discrete("ReduceLogSumExp").Bytes();
  // The first output, the ArgMax: read through its logits.
  absl::StatusOr<OnnxPolicy> p = OnnxPolicy::FromBytes(bytes, CartPole(), {});
  ASSERT_TRUE(p.ok()) << p.status();
  EXPECT_EQ(p->output(), "actions");
  EXPECT_EQ(p->output_kind(), OnnxOutputKind::kLogits);
  // The value head is not an action index.
  absl::StatusOr<OnnxPolicy> values =
      OnnxPolicy::FromBytes(bytes, CartPole(), {.output = "values"});
  ASSERT_FALSE(values.ok());
  EXPECT_THAT(std::string(values.status().message()),
              HasSubstr("output 'values' (action): holds one value per observation, but it is a "
                        "float computed by a Gemm"));
  EXPECT_THAT(std::string(values.status().message()),
              HasSubstr("the graph's outputs: actions, values, lp"));
  EXPECT_TRUE(OnnxPolicy::FromBytes(bytes, CartPole(),
                                    {.output = "values", .output_kind = OnnxOutputKind::kAction})
                  .ok());
  // A log-probability computed by reductions is named as one.
  absl::StatusOr<OnnxPolicy> lp = OnnxPolicy::FromBytes(bytes, CartPole(), {.output = "lp"});
  ASSERT_FALSE(lp.ok());
  EXPECT_THAT(std::string(lp.status().message()),
              HasSubstr("is computed through a ReduceLogSumExp (a reduction over the actions: a "
                        "log-probability)"));
  // SB3's own gathers at the chosen action: refused where the graph is compiled, saying why.
  const std::string gathered = Sb3Discrete("GatherElements").Bytes();
  ASSERT_TRUE(OnnxPolicy::FromBytes(gathered, CartPole(), {}).ok());
  absl::StatusOr<OnnxPolicy> g = OnnxPolicy::FromBytes(gathered, CartPole(), {.output = "lp"});
  ASSERT_FALSE(g.ok());
  EXPECT_THAT(std::string(g.status().message()),
              HasSubstr("node 'g_node' (op GatherElements): input 1"));
  EXPECT_THAT(std::string(g.status().message()), HasSubstr("read the policy from its action or "
                                                           "logits output"));
}

TEST(OnnxPolicyTest, ParsesOutputKindNames) {
  EXPECT_EQ(*ParseOnnxOutputKind("action"), OnnxOutputKind::kAction);
  EXPECT_EQ(*ParseOnnxOutputKind("probabilities"), OnnxOutputKind::kProbabilities);
  EXPECT_THAT(std::string(ParseOnnxOutputKind("argmax").status().message()),
              HasSubstr("output_kind = 'argmax'"));
}

}  // namespace
}  // namespace xrl::exports
