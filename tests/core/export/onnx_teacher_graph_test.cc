#include "core/export/onnx_teacher_graph.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "core/envs/registry.h"
#include "tests/core/export/onnx_model_builder.h"

namespace xrl::exports {
namespace {

using ::testing::HasSubstr;

// obs [N, 3] -> MatMul -> "y" [N, 1], and "s", the same through a ReduceSum (opset 11: axes as
// an attribute).
ModelBuilder TwoOutputs() {
  ModelBuilder b(11);
  b.Input("obs", {-1, 3});
  b.Init("w", {3, 1}, {1.0f, 2.0f, 3.0f});
  b.Node("MatMul", {"obs", "w"}, "y");
  onnx::NodeProto* sum = b.Node("ReduceSum", {"y"}, "s");
  ModelBuilder::IntsAttr(sum, "axes", {1});
  b.Output("y");
  b.Output("s");
  return b;
}

const envs::EnvSpec& Pendulum() { return **envs::FindEnv("Pendulum-v1"); }

TEST(OnnxTeacherGraphTest, EvaluatesBehindTheNormaliserAndRoundTripsItsSavedForm) {
  const VecNormalize norm{.mean = {1, 0, 0}, .var = {4, 1, 1}, .epsilon = 1e-8};
  absl::StatusOr<OnnxTeacherGraph> g =
      OnnxTeacherGraph::Load(TwoOutputs().Bytes(), Pendulum(), norm, {.output = "y"});
  ASSERT_TRUE(g.ok()) << g.status();
  float y = 0.0f;
  g->WithOutput(std::vector<float>{3.0f, 1.0f, 1.0f}, [&](std::span<const float> out) {
    ASSERT_EQ(out.size(), 1u);
    y = out[0];
  });
  EXPECT_NEAR(y, (3.0 - 1.0) / 2.0 + 2.0 + 3.0, 1e-5);
  EXPECT_EQ(LogProbabilityOp(g->graph()), "");
  absl::StatusOr<SavedOnnxTeacher> saved = ReadSavedOnnxTeacher(g->ToJson("action"));
  ASSERT_TRUE(saved.ok()) << saved.status();
  EXPECT_EQ(saved->env_id, "Pendulum-v1");
  EXPECT_EQ(saved->output, "y");
  EXPECT_EQ(saved->output_kind, "action");
  EXPECT_EQ(saved->bytes, g->bytes());
  ASSERT_TRUE(saved->obs_norm.has_value());
  EXPECT_EQ(saved->obs_norm->var, norm.var);
}

TEST(OnnxTeacherGraphTest, NamesTheReductionAnOutputIsComputedThrough) {
  absl::StatusOr<OnnxTeacherGraph> g =
      OnnxTeacherGraph::Load(TwoOutputs().Bytes(), Pendulum(), std::nullopt, {.output = "s"});
  ASSERT_TRUE(g.ok()) << g.status();
  EXPECT_EQ(LogProbabilityOp(g->graph()), "ReduceSum");
  EXPECT_EQ(g->graph().graph_outputs(), (std::vector<std::string>{"y", "s"}));
}

TEST(OnnxTeacherGraphTest, RefusesBadSavedForms) {
  absl::StatusOr<OnnxTeacherGraph> g =
      OnnxTeacherGraph::Load(TwoOutputs().Bytes(), Pendulum(), std::nullopt, {});
  ASSERT_TRUE(g.ok()) << g.status();
  nlohmann::json j = g->ToJson("action");
  EXPECT_TRUE(IsSavedOnnxTeacher(j));
  nlohmann::json broken = j;
  broken["onnx_base64"] = "%%%";
  EXPECT_THAT(std::string(ReadSavedOnnxTeacher(broken).status().message()),
              HasSubstr("onnx_base64: is not base64"));
  broken = j;
  broken.erase("obs_norm");
  EXPECT_THAT(std::string(ReadSavedOnnxTeacher(broken).status().message()), HasSubstr("obs_norm"));
  broken = j;
  broken["extra"] = 1;
  EXPECT_THAT(std::string(ReadSavedOnnxTeacher(broken).status().message()), HasSubstr("extra"));
  EXPECT_FALSE(IsSavedOnnxTeacher(nlohmann::json::array()));
  const VecNormalize narrow{.mean = {0}, .var = {1}};
  EXPECT_THAT(
      std::string(
          OnnxTeacherGraph::Load(TwoOutputs().Bytes(), Pendulum(), narrow, {}).status().message()),
      HasSubstr("obs_norm.mean"));
}

}  // namespace
}  // namespace xrl::exports
