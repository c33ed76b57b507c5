// Trees node for node equal to scikit-learn 1.2.1's on data full of ties (a feature repeated, a
// one-hot pair, rounded copies of a sensor, constant columns), for several random_state values,
// classification with and without (integer) sample weights, regression with exact and with
// arbitrary float targets: tests/testdata/sklearn_ties/sklearn_ties.json, written by
// make_sklearn_ties.py there. Every compared figure is bit for bit.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <set>
#include <span>
#include <string>
#include <vector>

#include "core/students/cart.h"
#include "core/util/file_io.h"
#include "tests/testdata_path.h"

namespace xrl::students {
namespace {

const nlohmann::json& Fixture() {
  static const nlohmann::json* fixture = new nlohmann::json(nlohmann::json::parse(
      *util::ReadFile(xrl::testing::TestDataPath("sklearn_ties/sklearn_ties.json"))));
  return *fixture;
}

std::vector<float> Obs(const nlohmann::json& set) {
  std::vector<float> obs;
  for (const nlohmann::json& row : set["obs"]) {
    for (const nlohmann::json& x : row) obs.push_back(static_cast<float>(x.get<double>()));
  }
  return obs;
}

// scikit-learn marks leaves with feature -2 and children -1; xrl with -1 and -1.
void ExpectSameStructure(const std::vector<TreeNode>& nodes, const nlohmann::json& want) {
  ASSERT_EQ(nodes.size(), want["feature"].size());
  for (size_t i = 0; i < nodes.size(); ++i) {
    SCOPED_TRACE(::testing::Message() << "node " << i);
    const TreeNode& n = nodes[i];
    const int feature = want["feature"][i].get<int>();
    ASSERT_EQ(n.feature, feature < 0 ? -1 : feature);
    if (feature >= 0) {
      EXPECT_EQ(n.threshold, want["threshold"][i].get<double>());
    }
    EXPECT_EQ(n.left, want["left"][i].get<int>());
    EXPECT_EQ(n.right, want["right"][i].get<int>());
    EXPECT_EQ(n.samples, want["n_node_samples"][i].get<int>());
    EXPECT_EQ(n.weighted_samples, want["weighted_n_node_samples"][i].get<double>());
    EXPECT_EQ(n.impurity, want["impurity"][i].get<double>());
  }
}

TEST(SklearnTiesTest, ClassificationTreesEqualScikitLearnsForEveryRandomState) {
  const nlohmann::json& sets = Fixture()["classification"];
  ASSERT_GE(sets.size(), 4u);
  for (const nlohmann::json& set : sets) {
    data::Dataset d;
    d.env_id = set["env_id"].get<std::string>();
    d.num_actions = set["num_actions"].get<int>();
    d.obs_dim = static_cast<int>(set["obs"][0].size());
    d.obs = Obs(set);
    d.actions = set["actions"].get<std::vector<int>>();
    const std::vector<double> weights = set["weights"].get<std::vector<double>>();
    for (const nlohmann::json& fit : set["fits"]) {
      const bool weighted = fit["weighted"].get<bool>();
      SCOPED_TRACE(::testing::Message()
                   << set["name"].get<std::string>() << " max_depth " << fit["max_depth"]
                   << " random_state " << fit["random_state"] << (weighted ? " weighted" : ""));
      CartOptions options;
      options.max_depth = fit["max_depth"].get<int>();
      options.random_state = fit["random_state"].get<int64_t>();
      const absl::StatusOr<DecisionTree> tree = FitCart(
          d, options, weighted ? std::span<const double>(weights) : std::span<const double>());
      ASSERT_TRUE(tree.ok()) << tree.status();
      const nlohmann::json& want = fit["nodes"];
      ExpectSameStructure(tree->nodes(), want);
      for (size_t i = 0; i < tree->nodes().size(); ++i) {
        EXPECT_EQ(tree->nodes()[i].value, want["value"][i].get<std::vector<double>>()) << i;
      }
    }
  }
}

TEST(SklearnTiesTest, RegressionTreesEqualScikitLearnsForEveryRandomState) {
  const nlohmann::json& sets = Fixture()["regression"];
  ASSERT_GE(sets.size(), 3u);
  for (const nlohmann::json& set : sets) {
    data::ContinuousDataset d;
    d.env_id = set["env_id"].get<std::string>();
    d.obs_dim = static_cast<int>(set["obs"][0].size());
    d.action_dim = 1;
    d.obs = Obs(set);
    for (double y : set["actions"].get<std::vector<double>>()) {
      d.actions.push_back(static_cast<float>(y));
    }
    for (const nlohmann::json& fit : set["fits"]) {
      SCOPED_TRACE(::testing::Message()
                   << set["name"].get<std::string>() << " max_depth " << fit["max_depth"]
                   << " random_state " << fit["random_state"]);
      CartOptions options = RegressionCartDefaults();
      options.max_depth = fit["max_depth"].get<int>();
      options.random_state = fit["random_state"].get<int64_t>();
      const absl::StatusOr<RegressionTree> tree = FitCart(d, options);
      ASSERT_TRUE(tree.ok()) << tree.status();
      const nlohmann::json& want = fit["nodes"];
      ExpectSameStructure(tree->nodes(), want);
      for (size_t i = 0; i < tree->nodes().size(); ++i) {
        EXPECT_EQ(tree->nodes()[i].value[0], want["value"][i].get<double>()) << i;
      }
    }
  }
}

// The fixture is a test of tie-breaking only if the seeds matter: on every dataset at least two
// random_state values give different trees.
TEST(SklearnTiesTest, TheRandomStateDecidesTheTreeOnTiedData) {
  for (const char* kind : {"classification", "regression"}) {
    for (const nlohmann::json& set : Fixture()[kind]) {
      std::set<std::string> trees;
      for (const nlohmann::json& fit : set["fits"]) trees.insert(fit["nodes"]["feature"].dump());
      EXPECT_GE(trees.size(), 2u) << set["name"];
    }
  }
}

TEST(SklearnTiesTest, RandomStateOutsideNumpysSeedsIsRejected) {
  CartOptions cart;
  cart.random_state = -1;
  EXPECT_EQ(cart.Validate().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(cart.Validate().message().find("random_state"), std::string::npos);
  cart.random_state = 4294967296;
  EXPECT_EQ(cart.Validate().code(), absl::StatusCode::kInvalidArgument);
  cart.random_state = 4294967295;
  EXPECT_TRUE(cart.Validate().ok());
  CartOptions regression = RegressionCartDefaults();
  regression.random_state = 4294967296;
  EXPECT_EQ(regression.Validate().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(regression.Validate().message().find("allowed 0..4294967295"), std::string::npos);
}

}  // namespace
}  // namespace xrl::students
