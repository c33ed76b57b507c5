#include "core/explain/tree_export.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "absl/strings/str_cat.h"
#include "core/data/dataset_io.h"
#include "core/students/cart.h"
#include "core/students/oblique_tree.h"
#include "tests/testdata_path.h"

namespace xrl::explain {
namespace {

students::DecisionTree CartPoleTree(int depth) {
  auto d =
      data::ReadCsv(xrl::testing::TestDataPath("reference/CartPole-v1_ppo_10k.csv"), "CartPole-v1");
  students::CartOptions options;
  options.max_depth = depth;
  return *students::FitCart(*d, options);
}

TEST(TreeExportTest, RulesJsonIsNestedWithNamesAndRoundTrips) {
  const students::DecisionTree tree = CartPoleTree(3);
  const nlohmann::json rules = TreeRulesJson(tree);
  EXPECT_EQ(rules["format"], "xrl.tree_rules");
  EXPECT_EQ(rules["depth"], 3);
  EXPECT_EQ(rules["leaves"], 8);
  const nlohmann::json& root = rules["tree"];
  EXPECT_EQ(root["split"], "Pole Angular Velocity");
  EXPECT_EQ(root["split_index"], 3);
  EXPECT_NEAR(root["split_condition"].get<double>(), -0.012077, 1e-6);
  EXPECT_EQ(root["samples"], 10000);
  EXPECT_EQ(root["children"][0]["nodeid"], root["yes"]);
  const nlohmann::json* leaf = &root;
  while (!leaf->contains("leaf")) leaf = &(*leaf)["children"][0];
  EXPECT_EQ((*leaf)["action_name"], "Push cart to the left");
  auto back = TreeFromRulesJson<rl::Discrete>(nlohmann::json::parse(rules.dump()));
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_TRUE(back->Equal(tree));
  nlohmann::json bad = rules;
  bad["tree"]["children"][1]["nodeid"] = 1;  // duplicate id
  EXPECT_FALSE(TreeFromRulesJson<rl::Discrete>(bad).ok());
}

// A Pendulum-v1 regression tree of depth 3 fitted to a smooth law of the observation.
students::RegressionTree PendulumTree() {
  data::ContinuousDataset d;
  d.env_id = "Pendulum-v1";
  d.obs_dim = 3;
  d.action_dim = 1;
  for (int i = 0; i < 200; ++i) {
    const float c = static_cast<float>(std::cos(0.1 * i));
    const float s = static_cast<float>(std::sin(0.1 * i));
    const float w = static_cast<float>((i % 17) - 8) * 0.5f;
    d.obs.insert(d.obs.end(), {c, s, w});
    d.actions.push_back(std::clamp(-2.0f * s - 0.1f * w, -2.0f, 2.0f));
  }
  students::CartOptions options = students::RegressionCartDefaults();
  options.max_depth = 3;
  return *students::FitCart(d, options);
}

// Issue 24: regression trees had rules JSON but no reader, so that serialiser could not
// round-trip.
TEST(TreeExportTest, RegressionRulesJsonRoundTripsAndLeavesShowValues) {
  const students::RegressionTree tree = PendulumTree();
  ASSERT_EQ(tree.depth(), 3);
  const nlohmann::json rules = TreeRulesJson(tree);
  EXPECT_EQ(rules["format"], "xrl.regression_tree_rules");
  EXPECT_FALSE(rules.contains("criterion"));
  EXPECT_EQ(rules["action_names"][0], "Torque");
  const nlohmann::json* leaf = &rules["tree"];
  while (!leaf->contains("leaf")) leaf = &(*leaf)["children"][1];
  EXPECT_EQ((*leaf)["leaf"], (*leaf)["value"]);
  EXPECT_EQ((*leaf)["rule"].get<std::string>().rfind("Torque = ", 0), 0u);
  auto back = TreeFromRulesJson<rl::Box>(nlohmann::json::parse(rules.dump()));
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_TRUE(back->Equal(tree));
  EXPECT_EQ(TreeRulesJson(*back), rules);
  // Each kind's reader refuses the other's rules.
  EXPECT_FALSE(TreeFromRulesJson<rl::Discrete>(rules).ok());
  EXPECT_FALSE(TreeFromRulesJson<rl::Box>(TreeRulesJson(CartPoleTree(1))).ok());
  nlohmann::json bad = rules;
  bad["tree"]["children"][0]["value"] = {1.0, 2.0};  // Pendulum-v1 has one action component
  EXPECT_FALSE(TreeFromRulesJson<rl::Box>(bad).ok());
  const std::string text = TreeRulesText(tree, 3);
  EXPECT_NE(text.find("|   |   |   |--- value: ["), std::string::npos) << text;
  EXPECT_NE(TreeRulesText(tree, 3, /*action_names=*/true).find("|--- Torque = "),
            std::string::npos);
  const std::string dot = TreeDot(tree);
  EXPECT_NE(dot.find("0 [label=\""), std::string::npos) << dot;
  EXPECT_NE(dot.find("squared_error = "), std::string::npos) << dot;
  EXPECT_NE(dot.find("\\nTorque = "), std::string::npos) << dot;
  EXPECT_EQ(dot.find("class = "), std::string::npos) << dot;
}

TEST(TreeExportTest, RulesJsonErrorsNameTheKey) {
  const nlohmann::json rules = TreeRulesJson(CartPoleTree(2));
  auto error = [](const nlohmann::json& j) {
    return std::string(TreeFromRulesJson<rl::Discrete>(j).status().message());
  };
  nlohmann::json bad = rules;
  bad.erase("criterion");  // every rules file has it
  EXPECT_EQ(error(bad), "criterion: required key is missing");
  bad = rules;
  bad["tree"]["children"][1]["nodeid"] = 1;
  EXPECT_EQ(error(bad), "tree.children[1].nodeid: duplicate id 1");
  bad = rules;
  bad["tree"]["children"][0]["split_condition"] = "low";
  EXPECT_EQ(error(bad), "tree.children[0].split_condition: must be a number, got \"low\"");
  bad = rules;
  bad["tree"]["children"][0].erase("children");
  EXPECT_EQ(error(bad), "tree.children[0].children: required key is missing");
  bad = rules;
  bad["tree"]["children"][1]["nodeid"] = 9;
  EXPECT_EQ(error(bad), "tree rules: node ids are not 0..(number of nodes - 1)");
  bad = rules;
  bad["version"] = 3;
  EXPECT_EQ(error(bad), "version: unsupported tree rules format version 3; this build reads 1");
}

TEST(TreeExportTest, RulesNestedTooDeepAreRefused) {
  nlohmann::json rules = TreeRulesJson(CartPoleTree(1));
  const nlohmann::json split = rules["tree"];
  nlohmann::json node = split["children"][0];
  for (int i = 1; i <= 1100; ++i) {
    nlohmann::json parent = split;
    parent["nodeid"] = i;
    parent["children"] = nlohmann::json::array({std::move(node)});
    node = std::move(parent);
  }
  rules["tree"] = std::move(node);
  EXPECT_NE(
      TreeFromRulesJson<rl::Discrete>(rules).status().message().find("deeper than 1000 levels"),
      std::string::npos);
}

TEST(TreeExportTest, TextUsesActionNamesOnRequest) {
  const std::string text = TreeRulesText(CartPoleTree(1), 3, /*action_names=*/true);
  EXPECT_EQ(text,
            "|--- Pole Angular Velocity <= -0.012\n"
            "|   |--- class: Push cart to the left\n"
            "|--- Pole Angular Velocity >  -0.012\n"
            "|   |--- class: Push cart to the right\n");
}

TEST(TreeExportTest, DotHasOneBoxPerNodeAndLabelledRootEdges) {
  const students::DecisionTree tree = CartPoleTree(2);
  const std::string dot = TreeDot(tree);
  EXPECT_EQ(dot.rfind("digraph Tree {", 0), 0u);
  for (size_t i = 0; i < tree.nodes().size(); ++i) {
    EXPECT_NE(dot.find(absl::StrCat("\n", i, " [label=")), std::string::npos) << i;
  }
  EXPECT_NE(dot.find("headlabel=\"True\""), std::string::npos);
  EXPECT_NE(dot.find("0 [label=\"Pole Angular Velocity <= -0.012"), std::string::npos);
  EXPECT_NE(dot.find("class = Push cart to the right"), std::string::npos);
  EXPECT_EQ(dot.substr(dot.size() - 2), "}\n");
}

// A CartPole-v1 tree built by hand: the root tests angle + 0.5 * angular velocity <= 0.01 (an
// oblique split), its right child cart position <= -2 (an axis-aligned one).
students::DecisionTree HandObliqueTree() {
  std::vector<students::TreeNode> nodes(5);
  nodes[0].feature = 2;
  nodes[0].split_features = {2, 3};
  nodes[0].split_weights = {1.0, 0.5};
  nodes[0].threshold = 0.01;
  nodes[0].left = 1;
  nodes[0].right = 2;
  nodes[2].feature = 0;
  nodes[2].threshold = -2.0;
  nodes[2].left = 3;
  nodes[2].right = 4;
  const std::vector<std::vector<double>> values = {{5, 5}, {5, 0}, {0, 5}, {0, 1}, {0, 4}};
  for (int i = 0; i < 5; ++i) {
    nodes[i].value = values[i];
    nodes[i].samples = static_cast<int>(values[i][0] + values[i][1]);
    nodes[i].weighted_samples = nodes[i].samples;
    nodes[i].action = values[i][1] > values[i][0] ? 1 : 0;
  }
  return students::DecisionTree("CartPole-v1", 4, 2, std::move(nodes));
}

TEST(TreeExportTest, ObliqueSplitsPrintWeightedSumsWithNames) {
  const students::DecisionTree tree = HandObliqueTree();
  EXPECT_EQ(TreeRulesText(tree, 2, /*action_names=*/true),
            "|--- Pole Angle + 0.5 * Pole Angular Velocity <= 0.01\n"
            "|   |--- class: Push cart to the left\n"
            "|--- Pole Angle + 0.5 * Pole Angular Velocity >  0.01\n"
            "|   |--- Cart Position <= -2.00\n"
            "|   |   |--- class: Push cart to the right\n"
            "|   |--- Cart Position >  -2.00\n"
            "|   |   |--- class: Push cart to the right\n");
  const nlohmann::json rules = TreeRulesJson(tree);
  EXPECT_EQ(rules["version"], 2);
  EXPECT_EQ(rules["tree"]["split"], "Pole Angle + 0.5 * Pole Angular Velocity");
  EXPECT_EQ(rules["tree"]["split_indices"], nlohmann::json({2, 3}));
  EXPECT_EQ(rules["tree"]["split_features"][1], "Pole Angular Velocity");
  const std::string dot = TreeDot(tree);
  EXPECT_NE(dot.find("0 [label=\"Pole Angle + 0.5 * Pole Angular Velocity <= 0.01\\n"),
            std::string::npos)
      << dot;
  // Negative and unit weights.
  std::vector<students::TreeNode> nodes = tree.nodes();
  nodes[0].split_weights = {-1.0, 0.25};
  EXPECT_EQ(TreeRulesJson(students::DecisionTree("CartPole-v1", 4, 2, nodes))["tree"]["split"],
            "-Pole Angle + 0.25 * Pole Angular Velocity");
  nodes[0].split_weights = {0.125, -1.0};
  EXPECT_EQ(TreeRulesJson(students::DecisionTree("CartPole-v1", 4, 2, nodes))["tree"]["split"],
            "0.125 * Pole Angle - Pole Angular Velocity");
  // Axis-aligned rules keep version 1.
  EXPECT_EQ(TreeRulesJson(CartPoleTree(2))["version"], 1);
}

TEST(TreeExportTest, ObliqueRulesJsonRoundTripsForBothKinds) {
  auto d =
      data::ReadCsv(xrl::testing::TestDataPath("reference/CartPole-v1_ppo_10k.csv"), "CartPole-v1");
  students::ObliqueOptions options;
  options.max_depth = 2;
  const students::DecisionTree tree = *students::FitObliqueTree(*d, options);
  ASSERT_TRUE(tree.has_oblique_splits());
  const auto back =
      TreeFromRulesJson<rl::Discrete>(nlohmann::json::parse(TreeRulesJson(tree).dump()));
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_TRUE(back->Equal(tree));
  const auto hand = TreeFromRulesJson<rl::Discrete>(TreeRulesJson(HandObliqueTree()));
  ASSERT_TRUE(hand.ok()) << hand.status();
  EXPECT_TRUE(hand->Equal(HandObliqueTree()));

  data::ContinuousDataset car;
  car.env_id = "MountainCarContinuous-v0";
  car.obs_dim = 2;
  car.action_dim = 1;
  for (int i = 0; i < 200; ++i) {
    const float x = -1.2f + 0.009f * i, v = 0.0007f * ((i * 37) % 200) - 0.07f;
    car.obs.insert(car.obs.end(), {x, v});
    car.actions.push_back(x + 10.0f * v > -0.3f ? 0.8f : -0.6f);
  }
  students::ObliqueOptions regression = students::RegressionObliqueDefaults();
  regression.max_depth = 2;
  const students::RegressionTree rtree = *students::FitObliqueTree(car, regression);
  ASSERT_TRUE(rtree.has_oblique_splits());
  const auto rback = TreeFromRulesJson<rl::Box>(nlohmann::json::parse(TreeRulesJson(rtree).dump()));
  ASSERT_TRUE(rback.ok()) << rback.status();
  EXPECT_TRUE(rback->Equal(rtree));

  // A malformed oblique split names the key.
  nlohmann::json broken = TreeRulesJson(HandObliqueTree());
  broken["tree"]["split_indices"] = {2};
  broken["tree"]["split_weights"] = {1.0};
  EXPECT_NE(
      std::string(TreeFromRulesJson<rl::Discrete>(broken).status().message()).find("split_indices"),
      std::string::npos);
}

}  // namespace
}  // namespace xrl::explain
