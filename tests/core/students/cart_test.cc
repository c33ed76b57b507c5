#include "core/students/cart.h"

#include <gtest/gtest.h>

#include <cmath>
#include <utility>
#include <vector>

#include "core/explain/tree_export.h"
#include "core/random/pcg64.h"
#include "tests/core/students/car_data.h"

namespace xrl::students {
namespace {

// A MountainCar-shaped dataset from a rule on the inputs.
data::Dataset FromRule(int n, uint64_t seed, int (*rule)(float, float)) {
  random::Pcg64 rng(seed);
  data::Dataset d;
  d.env_id = "MountainCar-v0";
  d.obs_dim = 2;
  d.num_actions = 3;
  for (int i = 0; i < n; ++i) {
    const float x = static_cast<float>(rng.Uniform(-1.2, 0.6));
    const float v = static_cast<float>(rng.Uniform(-0.07, 0.07));
    d.obs.push_back(x);
    d.obs.push_back(v);
    d.actions.push_back(rule(x, v));
  }
  return d;
}

int ByVelocity(float, float v) { return v > 0.01f ? 2 : 0; }
int Xor(float x, float v) { return ((x > -0.3f) != (v > 0.0f)) ? 2 : 0; }

TEST(CartTest, LearnsAThresholdHalfwayBetweenValues) {
  data::Dataset d;
  d.env_id = "MountainCar-v0";
  d.obs_dim = 2;
  d.num_actions = 3;
  d.obs = {0.f, 0.1f, 0.f, 0.2f, 0.f, 0.4f, 0.f, 0.5f};
  d.actions = {0, 0, 2, 2};
  auto tree = FitCart(d, {});
  ASSERT_TRUE(tree.ok()) << tree.status();
  ASSERT_EQ(tree->nodes().size(), 3u);
  EXPECT_EQ(tree->nodes()[0].feature, 1);
  EXPECT_DOUBLE_EQ(tree->nodes()[0].threshold, 0.2f / 2.0 + 0.4f / 2.0);
  EXPECT_EQ(tree->nodes()[1].action, 0);
  EXPECT_EQ(tree->nodes()[2].action, 2);
  EXPECT_EQ(tree->FeatureImportances(), (std::vector<double>{0.0, 1.0}));
}

// Issue 15: a cancelled distill went on fitting (the fit never looked at the token).
TEST(CartTest, StopsWhenCancelled) {
  const data::Dataset d = FromRule(5000, 2, Xor);
  util::CancelToken cancel;
  EXPECT_TRUE(FitCart(d, {}, {}, &cancel).ok());
  cancel.Cancel();
  const absl::StatusOr<DecisionTree> tree = FitCart(d, {}, {}, &cancel);
  EXPECT_EQ(tree.status().code(), absl::StatusCode::kCancelled);
}

TEST(CartTest, RecoversASimpleRuleExactly) {
  const data::Dataset d = FromRule(2000, 1, ByVelocity);
  CartOptions options;
  options.max_depth = 2;
  const DecisionTree tree = *FitCart(d, options);
  int errors = 0;
  for (int i = 0; i < d.size(); ++i) errors += tree.Act(d.row(i)) != d.actions[i];
  EXPECT_EQ(errors, 0);
  EXPECT_NEAR(tree.nodes()[0].threshold, 0.01, 1e-3);
  EXPECT_EQ(tree.depth(), 1);  // the pure children are not split further
}

// A split is made only if it lowers the impurity: constant labels give a single leaf, and so does
// data whose only candidate split leaves both sides as mixed as the parent. (scikit-learn would
// make that zero-gain split; the issue's rule is stricter.)
TEST(CartTest, SplitsOnlyWhenImpurityDrops) {
  const data::Dataset constant = FromRule(500, 2, [](float, float) { return 2; });
  EXPECT_EQ(FitCart(constant, {})->nodes().size(), 1u);
  data::Dataset mixed;
  mixed.env_id = "MountainCar-v0";
  mixed.obs_dim = 2;
  mixed.num_actions = 3;
  mixed.obs = {0.f, 0.f, 0.f, 0.f, 1.f, 0.f, 1.f, 0.f};
  mixed.actions = {0, 2, 0, 2};
  EXPECT_EQ(FitCart(mixed, {})->nodes().size(), 1u);
  mixed.actions = {0, 0, 0, 2};  // now the split helps
  EXPECT_EQ(FitCart(mixed, {})->nodes().size(), 3u);
}

TEST(CartTest, AbsentClassGetsZeroCountsAndIsNeverPredicted) {
  const data::Dataset d = FromRule(1000, 4, ByVelocity);  // never action 1
  const DecisionTree tree = *FitCart(d, {});
  for (const TreeNode& n : tree.nodes()) {
    ASSERT_EQ(n.value.size(), 3u);
    EXPECT_EQ(n.value[1], 0.0);
    EXPECT_NE(n.action, 1);
  }
}

TEST(CartTest, SampleWeightsShiftTheMajority) {
  data::Dataset d;
  d.env_id = "CartPole-v1";
  d.obs_dim = 4;
  d.num_actions = 2;
  for (int i = 0; i < 10; ++i) {
    d.obs.insert(d.obs.end(), {0.f, 0.f, 0.f, 0.f});
    d.actions.push_back(i < 7 ? 0 : 1);
  }
  EXPECT_EQ(FitCart(d, {})->nodes()[0].action, 0);
  std::vector<double> w(10, 1.0);
  for (int i = 7; i < 10; ++i) w[i] = 5.0;
  const DecisionTree weighted = *FitCart(d, {}, w);
  EXPECT_EQ(weighted.nodes()[0].action, 1);
  EXPECT_DOUBLE_EQ(weighted.nodes()[0].weighted_samples, 22.0);
  EXPECT_EQ(weighted.nodes()[0].samples, 10);
  w[0] = -1;
  EXPECT_FALSE(FitCart(d, {}, w).ok());
}

TEST(CartTest, MinSamplesLeafIsRespected) {
  const data::Dataset d = FromRule(300, 5, Xor);
  CartOptions options;
  options.max_depth = 6;
  options.min_samples_leaf = 40;
  const DecisionTree tree = *FitCart(d, options);
  EXPECT_GT(tree.nodes().size(), 3u);
  for (const TreeNode& n : tree.nodes()) EXPECT_GE(n.samples, 40);
}

TEST(CartTest, EntropyCriterionAndDeterminism) {
  const data::Dataset d = FromRule(1500, 6, Xor);
  CartOptions options;
  options.criterion = "entropy";
  options.max_depth = 4;
  const DecisionTree a = *FitCart(d, options);
  const DecisionTree b = *FitCart(d, options);
  EXPECT_TRUE(a.Equal(b));
  EXPECT_EQ(a.criterion(), "entropy");
  EXPECT_LE(a.nodes()[0].impurity, 1.0 + 1e-12);
}

TEST(CartTest, FlatJsonRoundTripIsExact) {
  CartOptions options;
  options.max_depth = 4;
  const DecisionTree tree = *FitCart(FromRule(800, 7, Xor), options);
  auto back = DecisionTree::FromJson(nlohmann::json::parse(tree.ToJson().dump()));
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_TRUE(back->Equal(tree));
  nlohmann::json bad = tree.ToJson();
  bad["version"] = 3;
  EXPECT_NE(DecisionTree::FromJson(bad).status().message().find("version 3"), std::string::npos);
  bad["version"] = 2;  // version 2 (oblique splits) needs their arrays
  EXPECT_NE(DecisionTree::FromJson(bad).status().message().find("split_features"),
            std::string::npos);
  bad = tree.ToJson();
  bad["nodes"]["left"][0] = 0;  // a cycle
  EXPECT_FALSE(DecisionTree::FromJson(bad).ok());
}

TEST(CartTest, OptionsValidateAndMapFromJson) {
  CartOptions o;
  o.max_depth = 0;
  EXPECT_EQ(o.Validate().message(), "max_depth = 0 is out of range: allowed 1..32");
  ASSERT_TRUE(ApplyJson(nlohmann::json{{"max_depth", 2}, {"criterion", "entropy"}}, &o).ok());
  EXPECT_EQ(o.max_depth, 2);
  EXPECT_FALSE(ApplyJson(nlohmann::json{{"depth", 2}}, &o).ok());
  EXPECT_FALSE(ApplyJson(nlohmann::json{{"max_depth", "2"}}, &o).ok());
  o.criterion = "mse";
  EXPECT_FALSE(o.Validate().ok());
}

TEST(CartTest, OptionsJsonRoundTripGivesEqualOptions) {
  CartOptions o;
  o.max_depth = 7;
  o.min_samples_split = 11;
  o.min_samples_leaf = 5;
  o.criterion = "entropy";
  o.merge_same_action_leaves = true;
  o.random_state = 4294967295;
  CartOptions back;
  ASSERT_TRUE(ApplyJson(nlohmann::json::parse(ToJson(o).dump()), &back).ok());
  EXPECT_EQ(back, o);
  EXPECT_EQ(ToJson(back).dump(),
            R"({"criterion":"entropy","max_depth":7,"merge_same_action_leaves":true,)"
            R"("min_samples_leaf":5,"min_samples_split":11,"random_state":4294967295})");
}

TEST(CartTest, OptionsJsonErrorsNameTheKeyAndLeaveTheOptions) {
  CartOptions o;
  const CartOptions before = o;
  auto error = [&](const char* text) {
    return std::string(ApplyJson(nlohmann::json::parse(text), &o).message());
  };
  EXPECT_EQ(error(R"({"max_depth": "x"})"), "max_depth: must be an integer, got \"x\"");
  EXPECT_EQ(error(R"({"min_samples_leaf": 1099511627776})"),
            "min_samples_leaf: must be an integer in -2147483648..2147483647, got 1099511627776");
  EXPECT_EQ(error(R"({"max_depth": 2.5})"), "max_depth: must be an integer, got 2.5");
  EXPECT_EQ(error(R"({"merge_same_action_leaves": 1})"),
            "merge_same_action_leaves: must be true or false, got 1");
  EXPECT_EQ(error(R"({"max_depth": 2, "depth": 2})"),
            "depth: unknown key; known keys: max_depth, min_samples_split, min_samples_leaf, "
            "criterion, merge_same_action_leaves, random_state");
  EXPECT_EQ(error(R"({"random_state": "0"})"), "random_state: must be an integer, got \"0\"");
  EXPECT_EQ(error("[]"), "must be a JSON object, got []");
  EXPECT_EQ(o, before);  // nothing applied from a rejected object
}

TEST(CartTest, FlatJsonErrorsNameTheKey) {
  const DecisionTree tree = *FitCart(FromRule(200, 3, ByVelocity), CartOptions());
  nlohmann::json j = tree.ToJson();
  j.erase("criterion");  // every saved tree has one
  EXPECT_EQ(DecisionTree::FromJson(j).status().message(), "criterion: required key is missing");
  j = tree.ToJson();
  j["criterion"] = "mse";
  EXPECT_NE(DecisionTree::FromJson(j).status().message().find("criterion = 'mse'"),
            std::string::npos);
  j = tree.ToJson();
  j["nodes"]["samples"][1] = 2.5;
  EXPECT_EQ(DecisionTree::FromJson(j).status().message(),
            "nodes.samples[1]: must be an integer, got 2.5");
  j = tree.ToJson();
  j["nodes"]["feature"][0] = int64_t{1} << 40;
  EXPECT_EQ(DecisionTree::FromJson(j).status().message(),
            "nodes.feature[0]: must be an integer in -2147483648..2147483647, got 1099511627776");
  j = tree.ToJson();
  j["format"] = "xrl.dataset";
  EXPECT_EQ(DecisionTree::FromJson(j).status().message(),
            "format: must be \"xrl.decision_tree\" for a decision tree file, got \"xrl.dataset\"");
  j["format"] = 5;  // once an exception from nlohmann's value()
  EXPECT_EQ(DecisionTree::FromJson(j).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(DecisionTree::FromJson(nlohmann::json(3)).status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST(CartTest, WeightsMustBeFiniteAndNonNegative) {
  const data::Dataset d = FromRule(50, 1, ByVelocity);
  std::vector<double> w(50, 1.0);
  EXPECT_TRUE(FitCart(d, CartOptions(), w).ok());
  w[7] = -0.5;
  absl::StatusOr<DecisionTree> bad = FitCart(d, CartOptions(), w);
  EXPECT_EQ(bad.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(bad.status().message().find("row 7"), std::string::npos) << bad.status();
  w[7] = std::nan("");
  EXPECT_NE(FitCart(d, CartOptions(), w).status().message().find("row 7"), std::string::npos);
  w[7] = INFINITY;
  EXPECT_FALSE(FitCart(d, CartOptions(), w).ok());
  w.resize(49);
  EXPECT_NE(FitCart(d, CartOptions(), w).status().message().find("49 entries"), std::string::npos);
}

using fixtures::CarData;

TEST(RegressionCartTest, StepFunctionIsRecoveredWithTheMidpointThreshold) {
  // Action -0.5 for velocity <= 0, +0.5 above; position is noise that must not be used.
  const auto d = CarData({{-0.5f, -0.02f}, {-0.4f, -0.01f}, {-0.6f, 0.01f}, {-0.45f, 0.03f}},
                         {-0.5f, -0.5f, 0.5f, 0.5f});
  CartOptions options = RegressionCartDefaults();
  options.max_depth = 3;
  const RegressionTree tree = *FitCart(d, options);
  ASSERT_EQ(tree.num_leaves(), 2);  // pure children stay leaves
  const TreeNode& root = tree.nodes()[0];
  EXPECT_EQ(root.feature, 1);
  EXPECT_EQ(root.threshold, static_cast<double>(-0.01f) / 2.0 + static_cast<double>(0.01f) / 2.0);
  EXPECT_DOUBLE_EQ(root.impurity, 0.25);  // mean 0, every squared error 0.25
  EXPECT_EQ(tree.nodes()[1].value[0], -0.5);
  EXPECT_EQ(tree.nodes()[2].value[0], 0.5);
  EXPECT_EQ(tree.nodes()[1].impurity, 0.0);
  EXPECT_EQ(tree.FeatureImportances(), (std::vector<double>{0.0, 1.0}));
  EXPECT_EQ(explain::TreeRulesText(tree, 2, /*action_names=*/true),
            "|--- Velocity <= 0.00\n|   |--- Force = -0.50\n|--- Velocity >  0.00\n"
            "|   |--- Force = 0.50\n");
}

TEST(RegressionCartTest, ConstantTargetGivesOneLeaf) {
  const auto d = CarData({{-0.5f, -0.02f}, {-0.4f, 0.01f}}, {0.3f, 0.3f});
  const RegressionTree tree = *FitCart(d, RegressionCartDefaults());
  EXPECT_EQ(tree.num_leaves(), 1);
  EXPECT_EQ(tree.FeatureImportances(), (std::vector<double>{0.0, 0.0}));
}

TEST(RegressionCartTest, WeightsMoveTheLeafMeanAndMinSamplesLeafIsKept) {
  const auto d = CarData({{-0.5f, 0.f}, {-0.4f, 0.f}, {-0.3f, 0.f}}, {0.f, 1.f, 1.f});
  CartOptions options = RegressionCartDefaults();
  options.max_depth = 1;
  options.min_samples_leaf = 2;  // the only allowed splits leave 2 rows on one side: none
  const RegressionTree one = *FitCart(d, options);
  ASSERT_EQ(one.num_leaves(), 1);
  const std::vector<double> weights = {2.0, 1.0, 1.0};
  const RegressionTree weighted = *FitCart(d, options, weights);
  EXPECT_DOUBLE_EQ(weighted.nodes()[0].value[0], 0.5);
  EXPECT_EQ(weighted.nodes()[0].weighted_samples, 4.0);
  const std::vector<double> bad = {1.0, -1.0, 1.0};
  EXPECT_EQ(FitCart(d, options, bad).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(RegressionCartTest, ActClipsToTheActionBox) {
  const auto d = CarData({{-0.5f, -0.02f}, {-0.4f, 0.02f}}, {-3.f, 3.f});
  const RegressionTree tree = *FitCart(d, RegressionCartDefaults());
  std::vector<float> a(1);
  const std::vector<float> left = {-0.5f, -0.02f};
  tree.Act(left, a);
  EXPECT_EQ(a[0], -1.f);
  EXPECT_EQ(tree.Predict(left)[0], -3.0);
}

TEST(RegressionCartTest, DiscreteEnvironmentDataIsRefused) {
  auto d = CarData({{-0.5f, 0.f}}, {0.f});
  d.env_id = "MountainCar-v0";
  EXPECT_EQ(FitCart(d, RegressionCartDefaults()).status().code(),
            absl::StatusCode::kInvalidArgument);
}

// Issue 24: FitRegressionCart took no cancel token, so a continuous fit could not be stopped.
TEST(RegressionCartTest, StopsWhenCancelled) {
  random::Pcg64 rng(3);
  std::vector<std::pair<float, float>> obs;
  std::vector<float> actions;
  for (int i = 0; i < 5000; ++i) {
    const float x = static_cast<float>(rng.Uniform(-1.2, 0.6));
    const float v = static_cast<float>(rng.Uniform(-0.07, 0.07));
    obs.push_back({x, v});
    actions.push_back(x * v > 0.0f ? 0.5f : -0.5f);
  }
  const data::ContinuousDataset d = CarData(obs, actions);
  util::CancelToken cancel;
  EXPECT_TRUE(FitCart(d, RegressionCartDefaults(), {}, &cancel).ok());
  cancel.Cancel();
  const absl::StatusOr<RegressionTree> tree = FitCart(d, RegressionCartDefaults(), {}, &cancel);
  EXPECT_EQ(tree.status().code(), absl::StatusCode::kCancelled);
}

// Issue 24: the option ranges were written twice (cart.cc, regression_cart.cc); now one
// CartOptions::Validate serves both kinds, and the criterion must suit the dataset.
TEST(CartOptionsTest, OneRangeCheckServesBothActionKinds) {
  for (const CartOptions& base : {CartOptions(), RegressionCartDefaults()}) {
    CartOptions o = base;
    o.max_depth = 33;
    EXPECT_EQ(o.ValidateFor<rl::Discrete>().message(), o.Validate().message());
    EXPECT_EQ(o.ValidateFor<rl::Box>().message(), "max_depth = 33 is out of range: allowed 1..32");
    o = base;
    o.min_samples_leaf = 0;
    EXPECT_EQ(o.ValidateFor<rl::Box>().message(),
              "min_samples_leaf = 0 is out of range: allowed 1..1000000000");
    o = base;
    o.min_samples_split = 1;
    EXPECT_EQ(o.ValidateFor<rl::Box>().message(),
              "min_samples_split = 1 is out of range: allowed 2..1000000000");
  }
  EXPECT_TRUE(CartOptions().ValidateFor<rl::Discrete>().ok());
  EXPECT_TRUE(RegressionCartDefaults().ValidateFor<rl::Box>().ok());
  EXPECT_NE(CartOptions().ValidateFor<rl::Box>().message().find("criterion = 'gini'"),
            std::string::npos);
  EXPECT_NE(RegressionCartDefaults().ValidateFor<rl::Discrete>().message().find(
                "criterion = 'squared_error'"),
            std::string::npos);
  CartOptions merge = RegressionCartDefaults();
  merge.merge_same_action_leaves = true;
  EXPECT_NE(merge.ValidateFor<rl::Box>().message().find("merge_same_action_leaves"),
            std::string::npos);
  // The fits apply the same checks.
  const auto d = CarData({{-0.5f, -0.02f}, {-0.4f, 0.01f}}, {0.1f, -0.7f});
  EXPECT_EQ(FitCart(d, CartOptions()).status().code(), absl::StatusCode::kInvalidArgument);
  CartOptions deep = RegressionCartDefaults();
  deep.max_depth = 0;
  EXPECT_EQ(FitCart(d, deep).status().message(), "max_depth = 0 is out of range: allowed 1..32");
  CartOptions read;
  ASSERT_TRUE(ApplyJson(ToJson(RegressionCartDefaults()), &read).ok());
  EXPECT_EQ(read, RegressionCartDefaults());
}

}  // namespace
}  // namespace xrl::students
