// Regression tree and linear student: analytic cases, options, clipping and round trips.
#include "core/students/regression_cart.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/data/dataset_io.h"
#include "core/explain/regression_tree_export.h"
#include "core/students/continuous_policy_file.h"
#include "core/students/linear_regression.h"
#include "core/students/r_squared.h"

namespace xrl::students {
namespace {

// MountainCarContinuous-v0 rows (position, velocity) with the given actions.
data::ContinuousDataset CarData(const std::vector<std::pair<float, float>>& obs,
                                const std::vector<float>& actions) {
  data::ContinuousDataset d;
  d.env_id = "MountainCarContinuous-v0";
  d.obs_dim = 2;
  d.action_dim = 1;
  for (const auto& [x, v] : obs) {
    d.obs.push_back(x);
    d.obs.push_back(v);
  }
  d.actions = actions;
  return d;
}

TEST(RegressionCartTest, StepFunctionIsRecoveredWithTheMidpointThreshold) {
  // Action -0.5 for velocity <= 0, +0.5 above; position is noise that must not be used.
  const auto d = CarData({{-0.5f, -0.02f}, {-0.4f, -0.01f}, {-0.6f, 0.01f}, {-0.45f, 0.03f}},
                         {-0.5f, -0.5f, 0.5f, 0.5f});
  RegressionCartOptions options;
  options.max_depth = 3;
  const RegressionTree tree = *FitRegressionCart(d, options);
  ASSERT_EQ(tree.num_leaves(), 2);  // pure children stay leaves
  const TreeNode& root = tree.nodes()[0];
  EXPECT_EQ(root.feature, 1);
  EXPECT_EQ(root.threshold, static_cast<double>(-0.01f) / 2.0 + static_cast<double>(0.01f) / 2.0);
  EXPECT_DOUBLE_EQ(root.impurity, 0.25);  // mean 0, every squared error 0.25
  EXPECT_EQ(tree.nodes()[1].value[0], -0.5);
  EXPECT_EQ(tree.nodes()[2].value[0], 0.5);
  EXPECT_EQ(tree.nodes()[1].impurity, 0.0);
  EXPECT_EQ(tree.FeatureImportances(), (std::vector<double>{0.0, 1.0}));
  EXPECT_EQ(explain::RegressionTreeRulesText(tree, 2, /*action_names=*/true),
            "|--- Velocity <= 0.00\n|   |--- Force = -0.50\n|--- Velocity >  0.00\n"
            "|   |--- Force = 0.50\n");
}

TEST(RegressionCartTest, ConstantTargetGivesOneLeaf) {
  const auto d = CarData({{-0.5f, -0.02f}, {-0.4f, 0.01f}}, {0.3f, 0.3f});
  const RegressionTree tree = *FitRegressionCart(d, {});
  EXPECT_EQ(tree.num_leaves(), 1);
  EXPECT_EQ(tree.FeatureImportances(), (std::vector<double>{0.0, 0.0}));
}

TEST(RegressionCartTest, WeightsMoveTheLeafMeanAndMinSamplesLeafIsKept) {
  const auto d = CarData({{-0.5f, 0.f}, {-0.4f, 0.f}, {-0.3f, 0.f}}, {0.f, 1.f, 1.f});
  RegressionCartOptions options;
  options.max_depth = 1;
  options.min_samples_leaf = 2;  // the only allowed splits leave 2 rows on one side: none
  const RegressionTree one = *FitRegressionCart(d, options);
  ASSERT_EQ(one.num_leaves(), 1);
  const std::vector<double> weights = {2.0, 1.0, 1.0};
  const RegressionTree weighted = *FitRegressionCart(d, options, weights);
  EXPECT_DOUBLE_EQ(weighted.nodes()[0].value[0], 0.5);
  EXPECT_EQ(weighted.nodes()[0].weighted_samples, 4.0);
  const std::vector<double> bad = {1.0, -1.0, 1.0};
  EXPECT_EQ(FitRegressionCart(d, options, bad).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(RegressionCartTest, ActClipsToTheActionBox) {
  const auto d = CarData({{-0.5f, -0.02f}, {-0.4f, 0.02f}}, {-3.f, 3.f});
  const RegressionTree tree = *FitRegressionCart(d, {});
  std::vector<float> a(1);
  const std::vector<float> left = {-0.5f, -0.02f};
  tree.Act(left, a);
  EXPECT_EQ(a[0], -1.f);
  EXPECT_EQ(tree.Predict(left)[0], -3.0);
}

TEST(RegressionCartTest, OptionsValidateAndMapToJson) {
  RegressionCartOptions o;
  o.max_depth = 0;
  EXPECT_NE(o.Validate().message().find("max_depth = 0"), std::string::npos);
  RegressionCartOptions read;
  ASSERT_TRUE(ApplyJson(ToJson(RegressionCartOptions{4, 5, 6}), &read).ok());
  EXPECT_EQ(read, (RegressionCartOptions{4, 5, 6}));
  EXPECT_FALSE(ApplyJson({{"criterion", "gini"}}, &read).ok());
  EXPECT_EQ(read, (RegressionCartOptions{4, 5, 6}));
}

TEST(RegressionCartTest, DiscreteEnvironmentDataIsRefused) {
  auto d = CarData({{-0.5f, 0.f}}, {0.f});
  d.env_id = "MountainCar-v0";
  EXPECT_EQ(FitRegressionCart(d, {}).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(RegressionTreeTest, JsonRoundTripIsExact) {
  const auto d = CarData({{-0.5f, -0.02f}, {-0.4f, -0.01f}, {-0.6f, 0.01f}, {-0.45f, 0.03f}},
                         {-0.5f, -0.1f, 0.2f, 0.5f});
  const RegressionTree tree = *FitRegressionCart(d, {});
  const auto back = RegressionTree::FromJson(nlohmann::json::parse(tree.ToJson().dump()));
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_TRUE(back->Equal(tree));
  nlohmann::json broken = tree.ToJson();
  broken["nodes"]["left"][0] = 0;  // a cycle
  EXPECT_FALSE(RegressionTree::FromJson(broken).ok());
  const nlohmann::json rules = explain::RegressionTreeRulesJson(tree);
  EXPECT_EQ(rules["tree"]["split"], "Velocity");
  EXPECT_EQ(rules["action_names"][0], "Force");
  const std::string dot = explain::RegressionTreeDot(tree);
  EXPECT_NE(dot.find("0 [label=\"Velocity <= "), std::string::npos) << dot;
  EXPECT_NE(dot.find("Force = "), std::string::npos) << dot;
  EXPECT_NE(dot.find("headlabel=\"True\""), std::string::npos);
}

TEST(LinearRegressionTest, RecoversAnExactLinearLawAndRidgeShrinks) {
  // action = 0.25 + 2 x - 10 v exactly (values chosen to be exact in float32 and double).
  std::vector<std::pair<float, float>> obs = {
      {-0.5f, 0.0f}, {-0.25f, 0.015625f}, {0.f, -0.03125f}, {0.25f, 0.0625f}, {-1.f, 0.f}};
  std::vector<float> actions;
  for (const auto& [x, v] : obs) actions.push_back(0.25f + 2 * x - 10 * v);
  const auto d = CarData(obs, actions);
  const LinearStudent ls = *FitLinearRegression(d, {});
  EXPECT_NEAR(ls.coef()[0], 2.0, 1e-12);
  EXPECT_NEAR(ls.coef()[1], -10.0, 1e-11);
  EXPECT_NEAR(ls.intercept()[0], 0.25, 1e-12);
  const LinearStudent ridge = *FitLinearRegression(d, {.alpha = 1.0});
  EXPECT_LT(std::abs(ridge.coef()[1]), 10.0);
  std::vector<double> pred;
  for (int i = 0; i < d.size(); ++i) {
    double p = 0;
    ls.Predict(d.row(i), {&p, 1});
    pred.push_back(p);
  }
  EXPECT_NEAR(RSquared(std::vector<double>(actions.begin(), actions.end()), pred, 1), 1.0, 1e-12);
  std::vector<float> a(1);
  const std::vector<float> far = {0.6f, -0.07f};  // 0.25 + 1.2 + 0.7 = 2.15: clipped
  ls.Act(far, a);
  EXPECT_EQ(a[0], 1.f);
  const auto back = LinearStudent::FromJson(nlohmann::json::parse(ls.ToJson().dump()));
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_TRUE(back->Equal(ls));
  EXPECT_FALSE(LinearRegressionOptions{.alpha = -1.0}.Validate().ok());
}

TEST(RSquaredTest, ConventionsOfScikitLearn) {
  const std::vector<double> y = {1.0, 2.0, 3.0};
  EXPECT_EQ(RSquared(y, y, 1), 1.0);
  const std::vector<double> mean = {2.0, 2.0, 2.0};
  EXPECT_EQ(RSquared(y, mean, 1), 0.0);
  EXPECT_EQ(RSquared(mean, mean, 1), 1.0);
  const std::vector<double> off = {2.0, 2.0, 2.5};
  EXPECT_EQ(RSquared(mean, off, 1), 0.0);
}

TEST(ContinuousPolicyFileTest, LoadsEveryContinuousFormat) {
  const auto d = CarData({{-0.5f, -0.02f}, {-0.4f, 0.01f}, {-0.3f, 0.03f}}, {0.1f, -0.7f, 0.4f});
  const RegressionTree tree = *FitRegressionCart(d, {});
  const LinearStudent linear = *FitLinearRegression(d, {});
  for (const nlohmann::json& j : {tree.ToJson(), linear.ToJson()}) {
    auto loaded = ContinuousPolicyFromJson(j);
    ASSERT_TRUE(loaded.ok()) << loaded.status();
    EXPECT_EQ((*loaded)->env_id(), "MountainCarContinuous-v0");
    std::vector<float> a(1), b(1);
    (*loaded)->Act(d.row(1), a);
    (j["format"] == "xrl.regression_tree" ? static_cast<const rl::ContinuousPolicy&>(tree) : linear)
        .Act(d.row(1), b);
    EXPECT_EQ(a, b);
  }
  const auto bad = ContinuousPolicyFromJson({{"format", "xrl.decision_tree"}});
  EXPECT_NE(bad.status().message().find("xrl.regression_tree"), std::string::npos);
}

TEST(ContinuousDatasetJsonTest, RoundTripsExactly) {
  auto d = CarData({{-0.5f, -0.02f}, {-0.4f, 0.01f}}, {0.1f, -0.7f});
  d.episode_ids = {0, 1};
  const auto back = data::ContinuousDatasetFromJson(
      nlohmann::json::parse(data::ContinuousDatasetToJson(d).dump()));
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->obs, d.obs);
  EXPECT_EQ(back->actions, d.actions);
  EXPECT_EQ(back->episode_ids, d.episode_ids);
  nlohmann::json wrong = data::ContinuousDatasetToJson(d);
  wrong["action_dim"] = 2;
  EXPECT_FALSE(data::ContinuousDatasetFromJson(wrong).ok());
}

TEST(ContinuousCsvTest, RoundTripsAndRefusesTheOtherKind) {
  const auto d = CarData({{-0.5f, -0.02f}, {-0.4f, 0.01f}}, {0.1f, -0.7f});
  const std::string csv = data::FormatContinuousCsv(d);
  const auto back = data::ParseContinuousCsv(csv, "MountainCarContinuous-v0");
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->obs, d.obs);
  EXPECT_EQ(back->actions, d.actions);
  EXPECT_EQ(data::ParseContinuousCsv(csv, "MountainCar-v0").status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(data::ParseCsv(csv, "MountainCarContinuous-v0").status().code(),
            absl::StatusCode::kInvalidArgument);
  const auto nan =
      data::ParseContinuousCsv("obs_0,obs_1,action\n0,0,nan\n", "MountainCarContinuous-v0");
  EXPECT_NE(nan.status().message().find("line 2, column 3"), std::string::npos) << nan.status();
  const auto probs =
      data::ParseContinuousCsv("obs_0,obs_1,action,prob_0\n0,0,0,1\n", "MountainCarContinuous-v0");
  EXPECT_FALSE(probs.ok());
}

}  // namespace
}  // namespace xrl::students
