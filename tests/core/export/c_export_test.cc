#include "core/export/c_export.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "core/data/dataset_io.h"
#include "core/export/student_export.h"
#include "core/students/cart.h"
#include "tests/testdata_path.h"

namespace xrl::exports {
namespace {

data::Dataset Reference(const std::string& env_id) {
  return *data::ReadCsv(xrl::testing::TestDataPath("reference/" + env_id + "_ppo_10k.csv"), env_id);
}

bool Contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST(CExportTest, StumpIsOneIfElseOnTheFloatThresholdWithNamesInComments) {
  std::vector<students::TreeNode> nodes(3);
  nodes[0] = {.feature = 2, .threshold = 0.1, .left = 1, .right = 2, .value = {3, 3}};
  nodes[1] = {.value = {3, 0}, .action = 0};
  nodes[2] = {.value = {0, 3}, .action = 1};
  const students::DecisionTree tree("CartPole-v1", 4, 2, nodes);
  absl::StatusOr<std::string> c = TreeToC(tree, "stump");
  ASSERT_TRUE(c.ok()) << c.status();
  // 0.1 lies above float(0.1) - 1 ulp = 0.099999994f and below float(0.1).
  EXPECT_TRUE(Contains(*c,
                       "int xrl_policy_stump(const float obs[4]) {\n"
                       "  if (obs[2] <= 0.099999994f) { /* Pole Angle <= 0.1 */\n"
                       "    return 0; /* Push cart to the left */\n"
                       "  } else {\n"
                       "    return 1; /* Push cart to the right */\n"
                       "  }\n"
                       "}\n"))
      << *c;
  EXPECT_TRUE(Contains(*c, " *   obs[3]: Pole Angular Velocity\n"));
  EXPECT_FALSE(Contains(*c, "#include"));
}

TEST(CExportTest, NamesMustBeIdentifierSuffixes) {
  const students::DecisionTree tree = *students::FitCart(Reference("CartPole-v1"), {});
  for (const std::string& bad :
       std::vector<std::string>{"", "a-b", "x y", std::string(65, 'a'), "semi;colon"}) {
    absl::StatusOr<std::string> c = TreeToC(tree, bad);
    EXPECT_EQ(c.status().code(), absl::StatusCode::kInvalidArgument) << bad;
    EXPECT_TRUE(Contains(std::string(c.status().message()), "name: ")) << c.status();
  }
  EXPECT_EQ(CName("CartPole-v1 tree-d3"), "cartpole_v1_tree_d3");
  EXPECT_EQ(CName(""), "policy");
  EXPECT_EQ(CName(std::string(100, 'A')).size(), 64u);
  EXPECT_TRUE(TreeToC(tree, CName("\xff\xfe weird */ name")).ok());
}

TEST(CExportTest, SameTreeSameText) {
  const data::Dataset d = Reference("MountainCar-v0");
  const students::DecisionTree tree = *students::FitCart(d, {.max_depth = 4});
  EXPECT_EQ(*TreeToC(tree, "t"), *TreeToC(*students::FitCart(d, {.max_depth = 4}), "t"));
}

TEST(CExportTest, LogisticRegressionWritesXrlsLogitsAndClasses) {
  const students::LogisticRegression model =
      *students::FitLogisticRegression(Reference("MountainCar-v0"), {.standardize = true});
  absl::StatusOr<std::string> c = LogRegToC(model, "mc_logreg");
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_TRUE(Contains(*c, "int xrl_policy_mc_logreg(const float obs[2]) {\n"));
  EXPECT_TRUE(Contains(*c, "static const int kClasses[2] = {0, 2};"));
  EXPECT_TRUE(Contains(*c, "logit[0] = 0.0;"));
  EXPECT_TRUE(Contains(*c, "/* Position, standardised */"));
  EXPECT_FALSE(Contains(*c, "exp("));
}

TEST(CExportTest, ExportStudentDispatchesAndRefusesOtherFormats) {
  const data::Dataset d = Reference("CartPole-v1");
  const students::DecisionTree tree = *students::FitCart(d, {});
  EXPECT_TRUE(Contains(*ExportStudent(tree, ExportFormat::kC, "x"), "xrl_policy_x"));
  EXPECT_EQ(ParseExportFormat("pmml").status().message(), "format: 'pmml' is not one of: onnx, c");
  EXPECT_EQ(*ParseExportFormat("onnx"), ExportFormat::kOnnx);
  EXPECT_EQ(FileExtension(ExportFormat::kC), ".c");
}

}  // namespace
}  // namespace xrl::exports
