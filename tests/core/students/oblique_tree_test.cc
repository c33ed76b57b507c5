// Oblique trees: a known oblique boundary is recovered at depth 1 (both action kinds), k = 1 is
// CART, options are validated, fits are deterministic, and the saved form round-trips.
#include "core/students/oblique_tree.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "core/students/cart.h"
#include "core/students/oblique_rounding.h"
#include "core/util/cancel_token.h"

namespace xrl::students {
namespace {

// Uniform in [lo, hi) from a fixed mt19937 stream (its raw output is portable).
float Uniform(std::mt19937& rng, float lo, float hi) {
  return lo + (hi - lo) * static_cast<float>(rng() % 1000000) / 1e6f;
}

// CartPole-v1 rows, features uniform in their own ranges (the angular velocity's spread is 4x the
// angle's), action 1 iff angle + 0.5 * angular velocity > 0.
data::Dataset PoleData(int n) {
  data::Dataset d;
  d.env_id = "CartPole-v1";
  d.obs_dim = 4;
  d.num_actions = 2;
  std::mt19937 rng(7);
  for (int i = 0; i < n; ++i) {
    const float x[4] = {Uniform(rng, -1, 1), Uniform(rng, -2, 2), Uniform(rng, -0.2f, 0.2f),
                        Uniform(rng, -0.8f, 0.8f)};
    d.obs.insert(d.obs.end(), x, x + 4);
    d.actions.push_back(static_cast<double>(x[2]) + 0.5 * x[3] > 0.0 ? 1 : 0);
  }
  return d;
}

double Accuracy(const DecisionTree& tree, const data::Dataset& d) {
  int same = 0;
  for (int i = 0; i < d.size(); ++i) same += tree.Act(d.row(i)) == d.actions[i];
  return static_cast<double>(same) / d.size();
}

CartOptions CartDepth(int depth, int64_t random_state = 0) {
  CartOptions o;
  o.max_depth = depth;
  o.random_state = random_state;
  return o;
}

ObliqueOptions Depth(int depth) {
  ObliqueOptions o;
  o.max_depth = depth;
  return o;
}

TEST(ObliqueTreeTest, RecoversAKnownObliqueBoundaryAtDepthOne) {
  const data::Dataset d = PoleData(2000);
  const absl::StatusOr<DecisionTree> tree = FitObliqueTree(d, Depth(1));
  ASSERT_TRUE(tree.ok()) << tree.status();
  const TreeNode& root = tree->nodes()[0];
  ASSERT_TRUE(root.is_oblique());
  EXPECT_EQ(root.split_features, (std::vector<int>{2, 3}));
  // The largest weight is +1: Pole Angle's; the velocity's is 0.5 in the features' own units.
  EXPECT_EQ(root.split_weights[0], 1.0);
  EXPECT_NEAR(root.split_weights[1], 0.5, 0.03);
  EXPECT_NEAR(root.threshold, 0.0, 0.01);
  EXPECT_GE(Accuracy(*tree, d), 0.995);
  // One axis-aligned split cannot do it.
  const DecisionTree cart = *FitCart(d, CartDepth(1));
  EXPECT_LT(Accuracy(cart, d), 0.9);
}

TEST(ObliqueTreeTest, RecoversARegressionBoundary) {
  // MountainCarContinuous-v0: force +1 iff position - 20 * velocity > 0.1, else -1.
  data::ContinuousDataset d;
  d.env_id = "MountainCarContinuous-v0";
  d.obs_dim = 2;
  d.action_dim = 1;
  std::mt19937 rng(3);
  for (int i = 0; i < 2000; ++i) {
    const float x = Uniform(rng, -1.2f, 0.6f), v = Uniform(rng, -0.07f, 0.07f);
    d.obs.push_back(x);
    d.obs.push_back(v);
    d.actions.push_back(static_cast<double>(x) - 20.0 * v > 0.1 ? 1.0f : -1.0f);
  }
  ObliqueOptions o = RegressionObliqueDefaults();
  o.max_depth = 1;
  const absl::StatusOr<RegressionTree> tree = FitObliqueTree(d, o);
  ASSERT_TRUE(tree.ok()) << tree.status();
  const TreeNode& root = tree->nodes()[0];
  ASSERT_TRUE(root.is_oblique());
  // Scaled so that the largest |weight| (velocity's, -20 per unit of position) is +1.
  EXPECT_EQ(root.split_weights[1], 1.0);
  EXPECT_NEAR(root.split_weights[0], -0.05, 0.003);
  int wrong = 0;
  for (int i = 0; i < d.size(); ++i) {
    float a = 0.0f;
    tree->Act(d.row(i), std::span<float>(&a, 1));
    wrong += std::abs(a - d.actions[i]) > 0.1f;
  }
  EXPECT_LE(wrong, 10);
}

TEST(ObliqueTreeTest, OneFeaturePerSplitIsCart) {
  const data::Dataset d = PoleData(500);
  ObliqueOptions o = Depth(3);
  o.max_split_features = 1;
  o.seed = 5;
  const DecisionTree oblique = *FitObliqueTree(d, o);
  const DecisionTree cart = *FitCart(d, CartDepth(3, 5));
  EXPECT_TRUE(oblique.Equal(cart));
  EXPECT_FALSE(oblique.has_oblique_splits());
}

TEST(ObliqueTreeTest, FitsAreDeterministicAndRoundTrip) {
  const data::Dataset d = PoleData(800);
  ObliqueOptions o = Depth(3);
  o.max_split_features = 3;
  const DecisionTree a = *FitObliqueTree(d, o);
  const DecisionTree b = *FitObliqueTree(d, o);
  EXPECT_TRUE(a.Equal(b));
  ASSERT_TRUE(a.has_oblique_splits());
  const nlohmann::json j = a.ToJson();
  EXPECT_EQ(j["version"], 2);
  const absl::StatusOr<DecisionTree> back = DecisionTree::FromJson(nlohmann::json::parse(j.dump()));
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_TRUE(back->Equal(a));
  // An axis-aligned tree keeps version 1 (its bytes are checked in tree_test.cc).
  EXPECT_EQ(FitCart(d, {})->ToJson()["version"], 1);

  nlohmann::json broken = j;
  broken["nodes"]["split_features"][0] = {3, 2};  // not ascending
  EXPECT_FALSE(DecisionTree::FromJson(broken).ok());
  broken = j;
  broken["nodes"]["split_weights"][0] = {1.0};  // lengths differ
  EXPECT_FALSE(DecisionTree::FromJson(broken).ok());
  broken = j;
  broken["nodes"].erase("split_weights");
  EXPECT_FALSE(DecisionTree::FromJson(broken).ok());
  broken = j;
  broken["version"] = 1;  // a version-1 reader would ignore the oblique arrays
  EXPECT_FALSE(DecisionTree::FromJson(broken).ok());
}

TEST(ObliqueTreeTest, RoundedSplitsRouteEveryTrainingRowAsBefore) {
  const data::Dataset d = PoleData(2000);
  ObliqueOptions exact = Depth(2);
  exact.round_splits = false;
  const DecisionTree raw = *FitObliqueTree(d, exact);
  const RoundedTree<rl::Discrete> rounded = RoundObliqueSplits(raw, d.obs);
  EXPECT_EQ(rounded.changed_rows, 0);
  EXPECT_EQ(CountChangedLeaves(raw, rounded.tree, d.obs), 0);
  const TreeNode& root = rounded.tree.nodes()[0];
  ASSERT_TRUE(root.is_oblique());
  ASSERT_GT(rounded.digits[0], 0);
  EXPECT_LT(rounded.digits[0], 6);  // a short rule, not 17 digits
  EXPECT_EQ(root.split_weights[1], RoundSignificant(root.split_weights[1], rounded.digits[0]));
  // The default fit is the rounded tree.
  EXPECT_TRUE(FitObliqueTree(d, Depth(2))->Equal(rounded.tree));
}

TEST(ObliqueTreeTest, RoundSignificantKeepsThatManyDigits) {
  EXPECT_EQ(RoundSignificant(0.123456, 2), 0.12);
  EXPECT_EQ(RoundSignificant(-4567.0, 1), -5000.0);
  EXPECT_EQ(RoundSignificant(0.0, 3), 0.0);
  EXPECT_EQ(RoundSignificant(0.1 + 0.2, 17), 0.1 + 0.2);
}

TEST(ObliqueTreeTest, OptionsAreValidatedByName) {
  const data::Dataset d = PoleData(50);
  const auto message = [&](ObliqueOptions o) {
    return std::string(FitObliqueTree(d, o).status().message());
  };
  ObliqueOptions o;
  o.max_depth = 9;
  EXPECT_EQ(message(o), "max_depth = 9 is out of range: allowed 1..8");
  o = {};
  o.max_depth = 0;
  EXPECT_NE(message(o).find("max_depth"), std::string::npos);
  o = {};
  o.max_split_features = 5;
  EXPECT_EQ(message(o), "max_split_features = 5 is out of range: allowed 1..4");
  o = {};
  o.max_split_features = 0;
  EXPECT_NE(message(o).find("max_split_features"), std::string::npos);
  o = {};
  o.seed = -1;
  EXPECT_NE(message(o).find("seed"), std::string::npos);
  o = {};
  o.min_samples_leaf = 0;
  EXPECT_NE(message(o).find("min_samples_leaf"), std::string::npos);
  o = RegressionObliqueDefaults();
  EXPECT_NE(message(o).find("criterion = 'squared_error'"), std::string::npos);
  ObliqueOptions read;
  EXPECT_TRUE(ApplyJson(ToJson(o), &read).ok());
  EXPECT_EQ(read, o);
  const absl::Status unknown = ApplyJson({{"depth", 2}}, &read);
  EXPECT_NE(std::string(unknown.message()).find("depth"), std::string::npos);
}

TEST(ObliqueTreeTest, CancelledFitFails) {
  const data::Dataset d = PoleData(200);
  util::CancelToken cancel;
  cancel.Cancel();
  EXPECT_EQ(FitObliqueTree(d, Depth(2), {}, &cancel).status().code(), absl::StatusCode::kCancelled);
}

TEST(ObliqueTreeTest, ImportancesShareAnObliqueSplit) {
  const DecisionTree tree = *FitObliqueTree(PoleData(1000), Depth(1));
  const std::vector<double> importance = tree.FeatureImportances();
  EXPECT_DOUBLE_EQ(importance[2], 0.5);
  EXPECT_DOUBLE_EQ(importance[3], 0.5);
  EXPECT_EQ(importance[0], 0.0);
}

}  // namespace
}  // namespace xrl::students
