// Agreement with scikit-learn 1.2.1's DecisionTreeClassifier on the reference datasets
// (tests/testdata/reference, copied from the project's shared reference set).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "core/data/dataset_io.h"
#include "core/explain/tree_export.h"
#include "core/students/cart.h"
#include "core/util/file_io.h"
#include "tests/testdata_path.h"

namespace xrl::students {
namespace {

nlohmann::json Reference() {
  return nlohmann::json::parse(
      *util::ReadFile(xrl::testing::TestDataPath("reference/sklearn_reference.json")));
}

data::Dataset Load(const std::string& env_id) {
  auto d =
      data::ReadCsv(xrl::testing::TestDataPath("reference/" + env_id + "_ppo_10k.csv"), env_id);
  EXPECT_TRUE(d.ok()) << d.status();
  return *d;
}

double Accuracy(const DecisionTree& tree, const data::Dataset& d) {
  int correct = 0;
  for (int i = 0; i < d.size(); ++i) correct += tree.Act(d.row(i)) == d.actions[i];
  return static_cast<double>(correct) / d.size();
}

class CartReferenceTest : public ::testing::TestWithParam<std::string> {};

TEST_P(CartReferenceTest, MatchesScikitLearnAtDepthsOneToFour) {
  const nlohmann::json ref = Reference()[GetParam()];
  const data::Dataset d = Load(GetParam());
  ASSERT_EQ(d.size(), ref["n"].get<int>());
  for (int depth = 1; depth <= 4; ++depth) {
    SCOPED_TRACE(depth);
    const nlohmann::json& r = ref["trees"][std::to_string(depth)];
    CartOptions options;
    options.max_depth = depth;
    auto tree = FitCart(d, options);
    ASSERT_TRUE(tree.ok()) << tree.status();
    EXPECT_NEAR(Accuracy(*tree, d), r["train_accuracy"].get<double>(), 1e-12);
    EXPECT_EQ(tree->num_leaves(), r["n_leaves"].get<int>());
    EXPECT_EQ(tree->depth(), r["depth"].get<int>());
    const std::vector<double> importances = tree->FeatureImportances();
    const auto want = r["feature_importances"].get<std::vector<double>>();
    for (size_t f = 0; f < want.size(); ++f) EXPECT_NEAR(importances[f], want[f], 1e-6) << f;
    // Same rules as export_text(decimals=6): same features, thresholds to 1e-6, same classes.
    // (No genuine ties occur on these datasets at depth <= 4: every rule agrees.)
    EXPECT_EQ(explain::TreeRulesText(*tree, 6), r["export_text"].get<std::string>());
  }
}

TEST_P(CartReferenceTest, MergingSameActionLeavesKeepsPredictions) {
  const data::Dataset d = Load(GetParam());
  CartOptions options;
  options.max_depth = 3;
  const DecisionTree tree = *FitCart(d, options);
  const DecisionTree merged = tree.MergeSameActionLeaves();
  EXPECT_LT(merged.num_leaves(), tree.num_leaves());
  for (int i = 0; i < d.size(); ++i) ASSERT_EQ(merged.Act(d.row(i)), tree.Act(d.row(i)));
  // No two sibling leaves predict the same action any more.
  for (const TreeNode& n : merged.nodes()) {
    if (n.is_leaf()) continue;
    const TreeNode& l = merged.nodes()[n.left];
    const TreeNode& r = merged.nodes()[n.right];
    EXPECT_FALSE(l.is_leaf() && r.is_leaf() && l.action == r.action);
  }
}

INSTANTIATE_TEST_SUITE_P(Reference, CartReferenceTest,
                         ::testing::Values("CartPole-v1", "MountainCar-v0"),
                         [](const ::testing::TestParamInfo<std::string>& p) {
                           return p.param == "CartPole-v1" ? std::string("CartPole")
                                                           : std::string("MountainCar");
                         });

// The reference depth-3 CartPole tree has two pairs of same-action sibling leaves.
TEST(CartReferenceTest, CartPoleDepthThreeMergesTwoPairs) {
  CartOptions options;
  options.max_depth = 3;
  options.merge_same_action_leaves = true;
  const DecisionTree merged = *FitCart(Load("CartPole-v1"), options);
  EXPECT_EQ(merged.num_leaves(), 6);
}

}  // namespace
}  // namespace xrl::students
