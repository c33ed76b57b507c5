#include "core/export/onnx_export.h"

#include <gtest/gtest.h>
#include <onnx/checker.h>

#include <algorithm>
#include <map>
#include <nlohmann/json.hpp>

#include "core/data/dataset_io.h"
#include "core/export/float32_threshold.h"
#include "core/export/onnx_model.h"
#include "core/students/cart.h"
#include "tests/testdata_path.h"

namespace xrl::exports {
namespace {

data::Dataset Reference(const std::string& env_id) {
  return *data::ReadCsv(xrl::testing::TestDataPath("reference/" + env_id + "_ppo_10k.csv"), env_id);
}

students::DecisionTree Tree(const std::string& env_id, int depth) {
  students::CartOptions options;
  options.max_depth = depth;
  return *students::FitCart(Reference(env_id), options);
}

onnx::ModelProto Parse(const std::string& bytes) {
  onnx::ModelProto model;
  EXPECT_TRUE(model.ParseFromString(bytes));
  return model;
}

const onnx::AttributeProto& Attribute(const onnx::NodeProto& node, const std::string& name) {
  for (const onnx::AttributeProto& a : node.attribute()) {
    if (a.name() == name) return a;
  }
  ADD_FAILURE() << "no attribute " << name;
  return node.attribute(0);
}

std::map<std::string, std::string> Metadata(const onnx::ModelProto& model) {
  std::map<std::string, std::string> m;
  for (const auto& p : model.metadata_props()) m[p.key()] = p.value();
  return m;
}

TEST(OnnxExportTest, TreeModelHasTheContractsVersionsShapesAndMetadata) {
  const students::DecisionTree tree = Tree("CartPole-v1", 3);
  absl::StatusOr<std::string> bytes = TreeToOnnx(tree);
  ASSERT_TRUE(bytes.ok()) << bytes.status();
  const onnx::ModelProto model = Parse(*bytes);
  EXPECT_NO_THROW(onnx::checker::check_model(model));
  EXPECT_EQ(model.ir_version(), 8);
  ASSERT_EQ(model.opset_import_size(), 2);
  EXPECT_EQ(model.opset_import(0).domain(), "");
  EXPECT_EQ(model.opset_import(0).version(), 17);
  EXPECT_EQ(model.opset_import(1).domain(), "ai.onnx.ml");
  EXPECT_EQ(model.opset_import(1).version(), 3);
  const std::map<std::string, std::string> meta = Metadata(model);
  EXPECT_EQ(meta.at("env_id"), "CartPole-v1");
  EXPECT_EQ(nlohmann::json::parse(meta.at("feature_names"))[2], "Pole Angle");
  EXPECT_EQ(nlohmann::json::parse(meta.at("action_names"))[1], "Push cart to the right");
  EXPECT_EQ(meta.at("xrl_student"), "decision_tree");
  EXPECT_EQ(meta.at("xrl_version"), std::string(XrlVersion()));
  const onnx::GraphProto& g = model.graph();
  ASSERT_EQ(g.node_size(), 1);
  EXPECT_EQ(g.node(0).op_type(), "TreeEnsembleClassifier");
  EXPECT_EQ(g.input(0).name(), "obs");
  EXPECT_EQ(g.input(0).type().tensor_type().shape().dim(1).dim_value(), 4);
  EXPECT_EQ(g.output(0).name(), "label");
  EXPECT_EQ(g.output(0).type().tensor_type().elem_type(), onnx::TensorProto::INT64);
  EXPECT_EQ(g.output(1).name(), "probabilities");
  EXPECT_EQ(g.output(1).type().tensor_type().shape().dim(1).dim_value(), 2);
  EXPECT_EQ(Attribute(g.node(0), "post_transform").s(), "NONE");
}

TEST(OnnxExportTest, ThresholdsAreTheLargestFloatBelowAndEveryLeafVotesForEveryClass) {
  const students::DecisionTree tree = Tree("MountainCar-v0", 4);  // action 1 never seen
  const onnx::ModelProto model = Parse(*TreeToOnnx(tree));
  const onnx::NodeProto& node = model.graph().node(0);
  const auto& values = Attribute(node, "nodes_values").floats();
  const auto& modes = Attribute(node, "nodes_modes").strings();
  ASSERT_EQ(values.size(), static_cast<int>(tree.nodes().size()));
  int leaves = 0;
  for (size_t i = 0; i < tree.nodes().size(); ++i) {
    const students::TreeNode& n = tree.nodes()[i];
    EXPECT_EQ(modes[i], n.is_leaf() ? "LEAF" : "BRANCH_LEQ");
    if (n.is_leaf()) {
      ++leaves;
      continue;
    }
    EXPECT_EQ(values[i], Float32AtMost(n.threshold));
    EXPECT_LE(static_cast<double>(values[i]), n.threshold);
    EXPECT_GT(static_cast<double>(std::nextafter(values[i], 1e30f)), n.threshold);
  }
  // Three votes per leaf, the leaf's action the unique largest.
  const auto& node_ids = Attribute(node, "class_nodeids").ints();
  const auto& class_ids = Attribute(node, "class_ids").ints();
  const auto& weights = Attribute(node, "class_weights").floats();
  ASSERT_EQ(weights.size(), 3 * leaves);
  for (int v = 0; v < weights.size(); v += 3) {
    const students::TreeNode& leaf = tree.nodes()[node_ids[v]];
    for (int c = 0; c < 3; ++c) {
      EXPECT_EQ(class_ids[v + c], c);
      EXPECT_EQ(node_ids[v + c], node_ids[v]);
      if (c != leaf.action) {
        EXPECT_LT(weights[v + c], weights[v + leaf.action]);
      }
    }
    EXPECT_NEAR(weights[v] + weights[v + 1] + weights[v + 2], 1.0, 1e-6);
  }
}

TEST(OnnxExportTest, TiedVotesAreBrokenTowardsTheLeafsAction) {
  // A stump whose right leaf is an even tie that xrl breaks to action 0.
  std::vector<students::TreeNode> nodes(3);
  nodes[0] = {.feature = 0, .threshold = 0.5, .left = 1, .right = 2, .value = {3, 3}};
  nodes[1] = {.value = {1, 2}, .action = 1};
  nodes[2] = {.value = {2, 2}, .action = 0};
  const students::DecisionTree tree("CartPole-v1", 4, 2, nodes);
  const onnx::NodeProto node = Parse(*TreeToOnnx(tree)).graph().node(0);
  const auto& weights = Attribute(node, "class_weights").floats();
  ASSERT_EQ(weights.size(), 4);
  EXPECT_FLOAT_EQ(weights[0], 1.0f / 3.0f);
  EXPECT_FLOAT_EQ(weights[1], 2.0f / 3.0f);
  EXPECT_EQ(weights[2], 0.5f);
  EXPECT_EQ(weights[3], std::nextafter(0.5f, 0.0f));
}

TEST(OnnxExportTest, SameTreeSameBytes) {
  const students::DecisionTree tree = Tree("CartPole-v1", 4);
  EXPECT_EQ(*TreeToOnnx(tree), *TreeToOnnx(Tree("CartPole-v1", 4)));
}

TEST(OnnxExportTest, MalformedTreesAreRefused) {
  std::vector<students::TreeNode> nodes(3);
  nodes[0] = {.feature = 7, .threshold = 0.5, .left = 1, .right = 2, .value = {3, 3}};
  nodes[1] = {.value = {1, 2}, .action = 1};
  nodes[2] = {.value = {2, 2}, .action = 0};
  EXPECT_EQ(TreeToOnnx(students::DecisionTree("CartPole-v1", 4, 2, nodes)).status().code(),
            absl::StatusCode::kInvalidArgument);
  nodes[0].feature = 0;
  EXPECT_EQ(TreeToOnnx(students::DecisionTree("Nope-v0", 4, 2, nodes)).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(TreeToOnnx(students::DecisionTree("CartPole-v1", 3, 2, nodes)).status().code(),
            absl::StatusCode::kInvalidArgument);
  nodes[1].left = 0;
  nodes[0].right = 1;  // both children the same node
  EXPECT_EQ(TreeToOnnx(students::DecisionTree("CartPole-v1", 4, 2, nodes)).status().code(),
            absl::StatusCode::kInvalidArgument);
}

// Scores of the folded model in double, as a runtime computes them (before float32 rounding).
std::vector<double> Scores(const FoldedLinear& f, int classes, std::span<const float> x) {
  std::vector<double> s(classes);
  const int d = static_cast<int>(x.size());
  for (int c = 0; c < classes; ++c) {
    s[c] = f.intercepts[c];
    for (int j = 0; j < d; ++j) s[c] += f.coefficients[c * d + j] * x[j];
  }
  return s;
}

TEST(OnnxExportTest, FoldedLogisticRegressionGivesXrlsProbabilities) {
  for (const std::string env : {"CartPole-v1", "MountainCar-v0"}) {
    for (bool standardize : {false, true}) {
      const data::Dataset d = Reference(env);
      const students::LogisticRegression model =
          *students::FitLogisticRegression(d, {.standardize = standardize});
      const FoldedLinear folded = FoldLogReg(model);
      for (int i = 0; i < d.size(); i += 97) {
        const std::vector<double> s = Scores(folded, model.num_actions(), d.row(i));
        std::vector<double> probs(model.num_actions());
        model.ActionProbabilities(d.row(i), probs);
        const double top = *std::max_element(s.begin(), s.end());
        double total = 0.0;
        for (double v : s) total += std::exp(v - top);
        for (int c = 0; c < model.num_actions(); ++c) {
          EXPECT_NEAR(std::exp(s[c] - top) / total, probs[c], 1e-9) << env << " row " << i;
        }
        EXPECT_EQ(std::max_element(s.begin(), s.end()) - s.begin(), model.Act(d.row(i)));
      }
      absl::StatusOr<std::string> bytes = LogRegToOnnx(model);
      ASSERT_TRUE(bytes.ok()) << bytes.status();
      const onnx::ModelProto m = Parse(*bytes);
      EXPECT_EQ(m.graph().node(0).op_type(), "LinearClassifier");
      EXPECT_EQ(Attribute(m.graph().node(0), "post_transform").s(), "SOFTMAX");
      EXPECT_EQ(Attribute(m.graph().node(0), "coefficients").floats_size(),
                model.num_actions() * model.obs_dim());
      EXPECT_EQ(Metadata(m).at("xrl_student"), "logistic_regression");
    }
  }
}

TEST(OnnxExportTest, AbsentClassGetsTheVeryLowIntercept) {
  const students::LogisticRegression model =
      *students::FitLogisticRegression(Reference("MountainCar-v0"), {});
  ASSERT_EQ(model.classes(), (std::vector<int>{0, 2}));
  const onnx::NodeProto node = Parse(*LogRegToOnnx(model)).graph().node(0);
  const auto& intercepts = Attribute(node, "intercepts").floats();
  const auto& coefficients = Attribute(node, "coefficients").floats();
  ASSERT_EQ(intercepts.size(), 3);
  EXPECT_EQ(intercepts[0], 0.0f);  // the binary model's lower class: logit 0
  EXPECT_EQ(intercepts[1], kAbsentClassIntercept);
  EXPECT_EQ(coefficients[2], 0.0f);
  EXPECT_EQ(coefficients[3], 0.0f);
  EXPECT_EQ(intercepts[2], static_cast<float>(model.intercept()[0]));
}

}  // namespace
}  // namespace xrl::exports
