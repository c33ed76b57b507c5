#include "core/export/onnx_graph.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <string>
#include <vector>

#include "core/envs/registry.h"
#include "core/explain/decision_explanation.h"
#include "core/export/onnx_policy.h"
#include "core/random/pcg64.h"
#include "tests/core/export/onnx_model_builder.h"

// Counts this binary's operator new calls while g_count_allocations is set (the interpreter's
// per-decision path must not allocate once warm). The replacements pair malloc with free; GCC
// cannot see that through the inlined allocator and warns.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
namespace {
std::atomic<bool> g_count_allocations{false};
std::atomic<int64_t> g_allocations{0};
}  // namespace

void* operator new(size_t n) {
  if (g_count_allocations.load(std::memory_order_relaxed)) ++g_allocations;
  void* p = std::malloc(n == 0 ? 1 : n);
  if (p == nullptr) throw std::bad_alloc();
  return p;
}
void* operator new[](size_t n) { return ::operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, size_t) noexcept { std::free(p); }
void operator delete[](void* p, size_t) noexcept { std::free(p); }

namespace xrl::exports {
namespace {

using ::testing::HasSubstr;

std::vector<float> Weights(int n, uint64_t seed) {
  random::Pcg64 rng(seed);
  std::vector<float> w(static_cast<size_t>(n));
  for (float& v : w) v = static_cast<float>(2.0 * rng.NextDouble() - 1.0);
  return w;
}

// What torch.onnx.export writes for a Stable-Baselines3 discrete policy's forward (smaller): a
// Flatten, a Gemm-Tanh actor to logits, Categorical's normalisation (ReduceLogSumExp, Sub), the
// mode as ArgMax of the Softmax reshaped to [-1] ("actions"), a value head ("values"), and the
// log-probability through Unsqueeze/Cast/GatherElements/Squeeze on the ArgMax ("log_prob").
struct Sb3Discrete {
  std::vector<float> w1 = Weights(32, 11), b1 = Weights(8, 12), w2 = Weights(16, 13),
                     b2 = Weights(2, 14), wv = Weights(4, 15);
  ModelBuilder Build(int opset = 17) const {
    ModelBuilder b(opset);
    b.Input("input", {1, 4});
    b.Init("w1", {8, 4}, w1);  // torch's Linear: B = W^T, transB = 1
    b.Init("b1", {8}, b1);
    b.Init("w2", {2, 8}, w2);
    b.Init("b2", {2}, b2);
    b.Init("wv", {4, 1}, wv);
    b.InitInt("minus_one", {1}, {-1});
    b.Node("Flatten", {"input"}, "flat");
    ModelBuilder::IntAttr(b.Node("Gemm", {"flat", "w1", "b1"}, "h1"), "transB", 1);
    b.Node("Tanh", {"h1"}, "a1");
    ModelBuilder::IntAttr(b.Node("Gemm", {"a1", "w2", "b2"}, "logits"), "transB", 1);
    onnx::NodeProto* lse = b.Node("ReduceLogSumExp", {"logits"}, "lse");
    ModelBuilder::IntsAttr(lse, "axes", {1});
    b.Node("Sub", {"logits", "lse"}, "norm");
    ModelBuilder::IntAttr(b.Node("Softmax", {"norm"}, "probs"), "axis", 1);
    onnx::NodeProto* am = b.Node("ArgMax", {"probs"}, "am");
    ModelBuilder::IntAttr(am, "axis", 1);
    ModelBuilder::IntAttr(am, "keepdims", 0);
    b.Node("Reshape", {"am", "minus_one"}, "actions");
    b.Node("MatMul", {"input", "wv"}, "values");
    b.Node("Unsqueeze", {"am", "minus_one"}, "am1");
    ModelBuilder::IntAttr(b.Node("Cast", {"am1"}, "am1_int"), "to", onnx::TensorProto::INT64);
    ModelBuilder::IntAttr(b.Node("GatherElements", {"norm", "am1_int"}, "lp1", "gather"), "axis",
                          1);
    b.Node("Squeeze", {"lp1", "minus_one"}, "log_prob");
    b.Output("actions", onnx::TensorProto::INT64);
    b.Output("values");
    b.Output("log_prob");
    return b;
  }
  // Categorical's normalised logits in double.
  std::vector<double> NormLogits(const std::vector<float>& x) const {
    std::vector<double> h(8), y(2);
    for (int j = 0; j < 8; ++j) {
      double s = b1[j];
      for (int i = 0; i < 4; ++i) s += double{x[i]} * w1[j * 4 + i];
      h[j] = std::tanh(s);
    }
    for (int j = 0; j < 2; ++j) {
      double s = b2[j];
      for (int i = 0; i < 8; ++i) s += h[i] * w2[j * 8 + i];
      y[j] = s;
    }
    const double lse = std::log(std::exp(y[0]) + std::exp(y[1]));
    return {y[0] - lse, y[1] - lse};
  }
};

absl::StatusOr<OnnxGraph> CompileBuilt(ModelBuilder& b, int obs_dim, OnnxGraphOptions options) {
  return OnnxGraph::Compile(b.model(), obs_dim, options);
}

TEST(OnnxGraphTest, ArgMaxOutputIsReadThroughTheScoresBehindItsSoftmax) {
  const Sb3Discrete net;
  ModelBuilder b = net.Build();
  absl::StatusOr<OnnxGraph> g = CompileBuilt(b, 4, {.output = "", .scores_behind_argmax = true});
  ASSERT_TRUE(g.ok()) << g.status();
  EXPECT_EQ(g->output(), "actions");
  EXPECT_TRUE(g->follows_argmax());
  EXPECT_EQ(g->output_producer(), "Sub");
  EXPECT_EQ(g->output_size(), 2);
  EXPECT_FALSE(g->output_is_int());
  // Flatten, Gemm+Tanh (fused), Gemm, ReduceLogSumExp, Sub: the value and log-probability heads,
  // the Softmax, ArgMax and Reshape never run.
  EXPECT_EQ(g->num_run_steps(), 5);
  EXPECT_EQ(g->num_model_nodes(), 14);
  random::Pcg64 rng(3);
  for (int t = 0; t < 50; ++t) {
    std::vector<float> x(4);
    for (float& v : x) v = static_cast<float>(4.0 * rng.NextDouble() - 2.0);
    std::vector<float> y(2);
    ASSERT_TRUE(g->Run(x, y).ok());
    const std::vector<double> want = net.NormLogits(x);
    EXPECT_NEAR(y[0], want[0], 1e-5);
    EXPECT_NEAR(y[1], want[1], 1e-5);
  }
}

TEST(OnnxGraphTest, ArgMaxOutputItselfIsTheIndexWhenNotFollowed) {
  const Sb3Discrete net;
  ModelBuilder b = net.Build();
  absl::StatusOr<OnnxGraph> g = CompileBuilt(b, 4, {.output = "actions"});
  ASSERT_TRUE(g.ok()) << g.status();
  EXPECT_FALSE(g->follows_argmax());
  EXPECT_TRUE(g->output_is_int());
  random::Pcg64 rng(4);
  for (int t = 0; t < 50; ++t) {
    std::vector<float> x(4);
    for (float& v : x) v = static_cast<float>(4.0 * rng.NextDouble() - 2.0);
    absl::StatusOr<OnnxTensor> y = g->Run(x);
    ASSERT_TRUE(y.ok());
    const std::vector<double> want = net.NormLogits(x);
    ASSERT_EQ(y->i.size(), 1u);
    if (std::abs(want[0] - want[1]) > 1e-5) {
      EXPECT_EQ(y->i[0], want[1] > want[0] ? 1 : 0);
    }
  }
}

TEST(OnnxGraphTest, OnlyTheChosenOutputsSubgraphRuns) {
  const Sb3Discrete net;
  ModelBuilder b = net.Build();
  absl::StatusOr<OnnxGraph> g = CompileBuilt(b, 4, {.output = "values"});
  ASSERT_TRUE(g.ok()) << g.status();
  EXPECT_EQ(g->num_run_steps(), 1);
  std::vector<float> x = {0.5f, -1.0f, 2.0f, 0.25f}, y(1);
  ASSERT_TRUE(g->Run(x, y).ok());
  double want = 0.0;
  for (int i = 0; i < 4; ++i) want += double{x[i]} * net.wv[i];
  EXPECT_NEAR(y[0], want, 1e-5);
}

TEST(OnnxGraphTest, RefusesIndicesThatDependOnTheObservationNamingTheNode) {
  const Sb3Discrete net;
  ModelBuilder b = net.Build();
  absl::StatusOr<OnnxGraph> g = CompileBuilt(b, 4, {.output = "log_prob"});
  ASSERT_FALSE(g.ok());
  EXPECT_THAT(g.status().message(), HasSubstr("node 'gather' (op GatherElements)"));
  EXPECT_THAT(g.status().message(), HasSubstr("depends on the observation"));
}

TEST(OnnxGraphTest, ImportedSb3ShapedTeacherActsOnTheLogits) {
  const Sb3Discrete net;
  ModelBuilder b = net.Build();
  absl::StatusOr<OnnxPolicy> p =
      OnnxPolicy::FromBytes(b.Bytes(), **envs::FindEnv("CartPole-v1"), {});
  ASSERT_TRUE(p.ok()) << p.status();
  EXPECT_EQ(p->output(), "actions");
  EXPECT_EQ(p->output_kind(), OnnxOutputKind::kLogits);
  random::Pcg64 rng(5);
  for (int t = 0; t < 100; ++t) {
    std::vector<float> x(4);
    for (float& v : x) v = static_cast<float>(4.0 * rng.NextDouble() - 2.0);
    const std::vector<double> want = net.NormLogits(x);
    if (std::abs(want[0] - want[1]) > 1e-5) {
      EXPECT_EQ(p->Act(x), want[1] > want[0] ? 1 : 0);
    }
    std::vector<double> probs(2);
    p->ActionProbabilities(x, probs);
    EXPECT_NEAR(probs[1], std::exp(want[1]), 1e-5);
  }
  // Asked for the action itself, the same graph gives the ArgMax index.
  absl::StatusOr<OnnxPolicy> action = OnnxPolicy::FromBytes(
      b.Bytes(), **envs::FindEnv("CartPole-v1"), {.output_kind = OnnxOutputKind::kAction});
  ASSERT_TRUE(action.ok()) << action.status();
  const std::vector<float> x = {0.1f, 0.2f, -0.3f, 0.4f};
  EXPECT_EQ(action->Act(x), p->Act(x));
}

TEST(OnnxGraphTest, ImportedTeacherIsExplainedFromItsLogits) {
  const Sb3Discrete net;
  ModelBuilder b = net.Build();
  absl::StatusOr<OnnxPolicy> p =
      OnnxPolicy::FromBytes(b.Bytes(), **envs::FindEnv("CartPole-v1"), {});
  ASSERT_TRUE(p.ok()) << p.status();
  const std::vector<float> x = {0.3f, -0.5f, 0.1f, 0.8f};
  absl::StatusOr<explain::DecisionExplanation> e = explain::ExplainDecision(*p, x);
  ASSERT_TRUE(e.ok()) << e.status();
  EXPECT_EQ(e->model, "imported_teacher");
  ASSERT_TRUE(e->teacher.has_value());
  EXPECT_FALSE(e->teacher->value.has_value());
  const std::vector<double> z = net.NormLogits(x);
  ASSERT_TRUE(e->teacher->margin.has_value());
  EXPECT_NEAR(*e->teacher->margin, z[e->action] - z[1 - e->action], 1e-5);
  ASSERT_EQ(e->teacher->sensitivity.size(), 4u);
  for (int j = 0; j < 4; ++j) {
    // The same central difference on the double-precision network.
    const double h = 1e-3f;
    std::vector<float> up = x, down = x;
    up[j] += static_cast<float>(h);
    down[j] -= static_cast<float>(h);
    const double want = (net.NormLogits(up)[e->action] - net.NormLogits(down)[e->action]) / (2 * h);
    EXPECT_NEAR(e->teacher->sensitivity[j].d_log_prob, want, 1e-3 * std::max(1.0, std::abs(want)))
        << j;
  }
}

TEST(OnnxGraphTest, ShapeComputationsFoldIntoConstants) {
  // Reshape(obs, Concat(Unsqueeze(Gather(Shape(obs), 0)), [4])) -> Identity: only the Reshape
  // and Identity depend on the observation.
  for (int opset : {11, 13, 17}) {
    ModelBuilder b(opset);
    b.Input("obs", {-1, 4});
    b.InitInt("zero", {}, {0});
    b.InitInt("four", {1}, {4});
    b.InitInt("axes0", {1}, {0});
    b.Node("Shape", {"obs"}, "shape");
    b.Node("Gather", {"shape", "zero"}, "n");
    onnx::NodeProto* u = b.Node(
        "Unsqueeze",
        opset < 13 ? std::vector<std::string>{"n"} : std::vector<std::string>{"n", "axes0"}, "n1");
    if (opset < 13) ModelBuilder::IntsAttr(u, "axes", {0});
    ModelBuilder::IntAttr(b.Node("Concat", {"n1", "four"}, "target"), "axis", 0);
    b.Node("Reshape", {"obs", "target"}, "r");
    b.Node("Identity", {"r"}, "out");
    b.Output("out");
    absl::StatusOr<OnnxGraph> g = CompileBuilt(b, 4, {});
    ASSERT_TRUE(g.ok()) << "opset " << opset << ": " << g.status();
    EXPECT_EQ(g->num_run_steps(), 2) << opset;
    EXPECT_EQ(g->output_shape(), (std::vector<int64_t>{1, 4}));
    std::vector<float> x = {1, 2, 3, 4}, y(4);
    ASSERT_TRUE(g->Run(x, y).ok());
    EXPECT_EQ(y, x);
  }
}

TEST(OnnxGraphTest, ShapesThatDependOnTheObservationAreRefused) {
  ModelBuilder b;
  b.Input("obs", {-1, 2});
  ModelBuilder::IntAttr(b.Node("Cast", {"obs"}, "shape_f"), "to", onnx::TensorProto::INT64);
  b.InitInt("two", {1}, {2});
  b.Node("Reshape", {"obs", "two"}, "r0");
  b.Node("Flatten", {"shape_f"}, "s2");
  b.Node("Reshape", {"r0", "shape_f"}, "out", "bad_reshape");
  b.Output("out");
  absl::StatusOr<OnnxGraph> g = CompileBuilt(b, 2, {});
  ASSERT_FALSE(g.ok());
  EXPECT_THAT(g.status().message(), HasSubstr("node 'bad_reshape' (op Reshape): input 1"));
}

TEST(OnnxGraphTest, GemmActivationAndMatMulBiasActivationFuse) {
  ModelBuilder b;
  b.Input("obs", {-1, 3});
  b.Init("w1", {3, 5}, Weights(15, 21));
  b.Init("b1", {5}, Weights(5, 22));
  b.Init("w2", {5, 2}, Weights(10, 23));
  b.Init("b2", {2}, Weights(2, 24));
  b.Node("MatMul", {"obs", "w1"}, "m1");
  b.Node("Add", {"b1", "m1"}, "h1");  // bias first, as some writers emit it
  b.Node("Relu", {"h1"}, "a1");
  b.Node("Gemm", {"a1", "w2", "b2"}, "h2");
  b.Node("Sigmoid", {"h2"}, "out");
  b.Output("out");
  absl::StatusOr<OnnxGraph> g = CompileBuilt(b, 3, {});
  ASSERT_TRUE(g.ok()) << g.status();
  EXPECT_EQ(g->num_run_steps(), 2);
  const std::vector<float> w1 = Weights(15, 21), b1 = Weights(5, 22), w2 = Weights(10, 23),
                           b2 = Weights(2, 24);
  const std::vector<float> x = {0.3f, -1.2f, 0.7f};
  std::vector<double> h(5);
  for (int j = 0; j < 5; ++j) {
    double s = b1[j];
    for (int i = 0; i < 3; ++i) s += double{x[i]} * w1[i * 5 + j];
    h[j] = std::max(s, 0.0);
  }
  std::vector<float> y(2);
  ASSERT_TRUE(g->Run(x, y).ok());
  for (int j = 0; j < 2; ++j) {
    double s = b2[j];
    for (int i = 0; i < 5; ++i) s += h[i] * w2[i * 2 + j];
    EXPECT_NEAR(y[j], 1.0 / (1.0 + std::exp(-s)), 1e-6);
  }
}

TEST(OnnxGraphTest, RunAllocatesNothingOnceWarm) {
  const Sb3Discrete net;
  ModelBuilder b = net.Build();
  absl::StatusOr<OnnxPolicy> p =
      OnnxPolicy::FromBytes(b.Bytes(), **envs::FindEnv("CartPole-v1"), {});
  ASSERT_TRUE(p.ok()) << p.status();
  const std::vector<float> x = {0.1f, -0.2f, 0.3f, 0.05f};
  int sink = p->Act(x);
  g_allocations = 0;
  g_count_allocations = true;
  for (int t = 0; t < 100; ++t) sink += p->Act(x);
  g_count_allocations = false;
  EXPECT_EQ(g_allocations.load(), 0);
  EXPECT_GE(sink, 0);
}

TEST(OnnxGraphTest, UnsupportedOpsAreRefusedListingTheSupportedOnes) {
  ModelBuilder b;
  b.Input("obs", {-1, 4});
  b.InitInt("reps", {2}, {1, 2});
  b.Node("Tile", {"obs", "reps"}, "out", "tiler");
  b.Output("out");
  absl::StatusOr<OnnxGraph> g = CompileBuilt(b, 4, {});
  ASSERT_FALSE(g.ok());
  EXPECT_THAT(g.status().message(),
              HasSubstr("node 'tiler' (op Tile): op 'Tile' is not supported"));
  EXPECT_THAT(g.status().message(), HasSubstr("supported ops: Abs, Add, ArgMax, Cast"));
  EXPECT_THAT(g.status().message(), HasSubstr("GatherElements"));
  EXPECT_THAT(g.status().message(), HasSubstr("ReduceLogSumExp"));
}

TEST(OnnxGraphTest, ConstantNodesAndAttributeFormsOfOlderOpsets) {
  // Opset 9: Clip bounds and Slice bounds are attributes; opset 13: inputs.
  for (int opset : {9, 13}) {
    ModelBuilder b(opset);
    b.Input("obs", {-1, 4});
    b.Constant("scale", {1}, {2.0f});
    b.Node("Mul", {"obs", "scale"}, "m");
    onnx::NodeProto* clip = nullptr;
    onnx::NodeProto* slice = nullptr;
    if (opset < 11) {
      clip = b.Node("Clip", {"m"}, "c");
      ModelBuilder::FloatAttr(clip, "min", -1.0f);
      ModelBuilder::FloatAttr(clip, "max", 3.0f);
      slice = b.Node("Slice", {"c"}, "out");
      ModelBuilder::IntsAttr(slice, "starts", {1});
      ModelBuilder::IntsAttr(slice, "ends", {100});
      ModelBuilder::IntsAttr(slice, "axes", {1});
    } else {
      b.Init("lo", {}, {-1.0f});
      b.Init("hi", {}, {3.0f});
      b.InitInt("starts", {1}, {1});
      b.InitInt("ends", {1}, {100});
      b.InitInt("axes", {1}, {1});
      b.Node("Clip", {"m", "lo", "hi"}, "c");
      b.Node("Slice", {"c", "starts", "ends", "axes"}, "out");
    }
    b.Output("out");
    absl::StatusOr<OnnxGraph> g = CompileBuilt(b, 4, {});
    ASSERT_TRUE(g.ok()) << "opset " << opset << ": " << g.status();
    std::vector<float> x = {0.25f, -4.0f, 1.0f, 2.0f}, y(3);
    ASSERT_TRUE(g->Run(x, y).ok());
    EXPECT_EQ(y, (std::vector<float>{-1.0f, 2.0f, 3.0f})) << opset;
  }
}

TEST(OnnxGraphTest, AttributesInTheWrongFormForTheOpsetAreRefused) {
  ModelBuilder b(13);
  b.Input("obs", {-1, 4});
  onnx::NodeProto* u = b.Node("Unsqueeze", {"obs"}, "out", "unsq");
  ModelBuilder::IntsAttr(u, "axes", {0});
  b.Output("out");
  absl::StatusOr<OnnxGraph> g = CompileBuilt(b, 4, {});
  ASSERT_FALSE(g.ok());
  EXPECT_THAT(g.status().message(),
              HasSubstr("node 'unsq' (op Unsqueeze): attribute 'axes' is an input at opset 13"));
}

}  // namespace
}  // namespace xrl::exports
