// The one tree type: the saved flat forms of both kinds round-trip, and files written by earlier
// builds load and re-serialise to the same bytes.
#include "core/students/tree.h"

#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

#include "core/explain/tree_export.h"
#include "core/students/cart.h"
#include "tests/core/students/car_data.h"

namespace xrl::students {
namespace {

using fixtures::CarData;

TEST(RegressionTreeTest, JsonRoundTripIsExact) {
  const auto d = CarData({{-0.5f, -0.02f}, {-0.4f, -0.01f}, {-0.6f, 0.01f}, {-0.45f, 0.03f}},
                         {-0.5f, -0.1f, 0.2f, 0.5f});
  const RegressionTree tree = *FitCart(d, RegressionCartDefaults());
  const auto back = RegressionTree::FromJson(nlohmann::json::parse(tree.ToJson().dump()));
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_TRUE(back->Equal(tree));
  nlohmann::json broken = tree.ToJson();
  broken["nodes"]["left"][0] = 0;  // a cycle
  EXPECT_FALSE(RegressionTree::FromJson(broken).ok());
  const nlohmann::json rules = explain::TreeRulesJson(tree);
  EXPECT_EQ(rules["tree"]["split"], "Velocity");
  EXPECT_EQ(rules["action_names"][0], "Force");
  const std::string dot = explain::TreeDot(tree);
  EXPECT_NE(dot.find("0 [label=\"Velocity <= "), std::string::npos) << dot;
  EXPECT_NE(dot.find("Force = "), std::string::npos) << dot;
  EXPECT_NE(dot.find("headlabel=\"True\""), std::string::npos);
}

// A tree saved by an earlier build (format version 1, written before the JSON reader) still loads.
TEST(TreeTest, LoadsADecisionTreeSavedBefore) {
  const auto tree = DecisionTree::FromJson(nlohmann::json::parse(R"({
      "format": "xrl.decision_tree", "version": 1, "env_id": "MountainCar-v0", "obs_dim": 2,
      "num_actions": 3, "criterion": "gini",
      "nodes": {"feature": [1, -1, -1], "threshold": [0.01, 0.0, 0.0], "left": [1, -1, -1],
                "right": [2, -1, -1], "samples": [10, 6, 4], "weighted_samples": [10.0, 6.0, 4.0],
                "impurity": [0.48, 0.0, 0.0], "value": [[6.0, 0.0, 4.0], [6.0, 0.0, 0.0],
                [0.0, 0.0, 4.0]]}})"));
  ASSERT_TRUE(tree.ok()) << tree.status();
  EXPECT_EQ(tree->Act(std::vector<float>{0.0f, 0.02f}), 2);
  EXPECT_EQ(tree->Act(std::vector<float>{0.0f, 0.0f}), 0);
}

// The stored bytes of both formats, as d8034cd wrote them (nlohmann's dump: sorted keys, no
// spaces), load and dump back unchanged.
TEST(TreeTest, StoredBytesOfBothFormatsAreKept) {
  const std::string decision =
      R"({"criterion":"entropy","env_id":"CartPole-v1","format":"xrl.decision_tree","nodes":)"
      R"({"feature":[2,-1,-1],"impurity":[1.0,0.0,0.0],"left":[1,-1,-1],"right":[2,-1,-1],)"
      R"("samples":[4,2,2],"threshold":[0.5,0.0,0.0],"value":[[2.0,2.0],[2.0,0.0],[0.0,2.0]],)"
      R"("weighted_samples":[4.0,2.0,2.0]},"num_actions":2,"obs_dim":4,"version":1})";
  const auto d = DecisionTree::FromJson(nlohmann::json::parse(decision));
  ASSERT_TRUE(d.ok()) << d.status();
  EXPECT_EQ(d->ToJson().dump(), decision);
  const std::string regression =
      R"({"action_high":[2.0],"action_low":[-2.0],"env_id":"Pendulum-v1",)"
      R"("format":"xrl.regression_tree","nodes":{"feature":[1,-1,-1],)"
      R"("impurity":[0.25,0.0,0.0],"left":[1,-1,-1],"right":[2,-1,-1],"samples":[4,2,2],)"
      R"("threshold":[0.5,0.0,0.0],"value":[[0.0],[-0.5],[0.5]],)"
      R"("weighted_samples":[4.0,2.0,2.0]},"obs_dim":3,"version":1})";
  const auto r = RegressionTree::FromJson(nlohmann::json::parse(regression));
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->ToJson().dump(), regression);
  EXPECT_EQ(r->criterion(), "squared_error");
  // Each kind refuses the other's file, and a decision tree refuses the regression criterion.
  EXPECT_FALSE(DecisionTree::FromJson(nlohmann::json::parse(regression)).ok());
  EXPECT_FALSE(RegressionTree::FromJson(nlohmann::json::parse(decision)).ok());
  nlohmann::json squared = nlohmann::json::parse(decision);
  squared["criterion"] = "squared_error";
  EXPECT_NE(DecisionTree::FromJson(squared).status().message().find("criterion"),
            std::string::npos);
}

}  // namespace
}  // namespace xrl::students
