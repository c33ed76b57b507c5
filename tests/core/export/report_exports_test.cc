#include "core/export/report_exports.h"

#include <gtest/gtest.h>
#include <onnx/onnx_pb.h>

#include "tests/core/report/report_fixtures.h"

namespace xrl::exports {
namespace {

TEST(ReportExportsTest, EveryTreeAndTheLogisticRegressionAsOnnxAndC) {
  const report::ReportInput input = report::testing::CartPoleInput();
  absl::StatusOr<std::vector<report::ReportFile>> files = StudentExportFiles(input);
  ASSERT_TRUE(files.ok()) << files.status();
  std::vector<std::string> paths;
  for (const report::ReportFile& f : *files) paths.push_back(f.path);
  EXPECT_EQ(paths, (std::vector<std::string>{
                       "rules/cartpole-v1-tree-d1.onnx", "rules/cartpole-v1-tree-d1.c",
                       "rules/cartpole-v1-tree-d3.onnx", "rules/cartpole-v1-tree-d3.c",
                       "rules/cartpole-v1-logreg.onnx", "rules/cartpole-v1-logreg.c"}));
  onnx::ModelProto model;
  ASSERT_TRUE(model.ParseFromString((*files)[2].content));
  EXPECT_EQ(model.graph().node(0).op_type(), "TreeEnsembleClassifier");
  ASSERT_TRUE(model.ParseFromString((*files)[4].content));
  EXPECT_EQ(model.graph().node(0).op_type(), "LinearClassifier");
  EXPECT_NE((*files)[3].content.find("int xrl_policy_cartpole_v1_tree_d3(const float obs[4])"),
            std::string::npos);
  // Deterministic: the same results give the same bytes.
  absl::StatusOr<std::vector<report::ReportFile>> again = StudentExportFiles(input);
  for (size_t i = 0; i < files->size(); ++i) EXPECT_EQ((*again)[i].content, (*files)[i].content);
}

TEST(ReportExportsTest, AMalformedTreeNamesItsFile) {
  report::ReportInput input = report::testing::CartPoleInput();
  input.envs[0].trees.erase("tree-d1");
  input.envs[0].trees.emplace("tree-d1", students::DecisionTree("CartPole-v1", 3, 2, {{}}));
  absl::StatusOr<std::vector<report::ReportFile>> files = StudentExportFiles(input);
  EXPECT_EQ(files.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(files.status().message().substr(0, 32), "rules/cartpole-v1-tree-d1.onnx: ");
}

}  // namespace
}  // namespace xrl::exports
