// Agreement with scikit-learn 1.2.1's DecisionTreeRegressor, LinearRegression and Ridge on the
// continuous-action reference datasets (tests/testdata/reference, copied from the project's
// shared reference set): every node's feature, threshold, value, sample count and impurity, R^2,
// importances and export_text at depths 1-4; linear coefficients to 1e-9 relative.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/data/dataset_io.h"
#include "core/explain/tree_export.h"
#include "core/students/cart.h"
#include "core/students/linear_regression.h"
#include "core/students/r_squared.h"
#include "core/util/file_io.h"
#include "tests/env_param_name.h"
#include "tests/testdata_path.h"

namespace xrl::students {
namespace {

nlohmann::json Reference(const std::string& env_id) {
  return nlohmann::json::parse(*util::ReadFile(
      xrl::testing::TestDataPath("reference/sklearn_regression_reference.json")))[env_id];
}

data::ContinuousDataset Load(const std::string& env_id) {
  auto d = data::ReadCsv<rl::Box>(
      xrl::testing::TestDataPath("reference/" + env_id + "_controller_10k.csv"), env_id);
  EXPECT_TRUE(d.ok()) << d.status();
  return *d;
}

std::vector<double> Targets(const data::ContinuousDataset& d) {
  return std::vector<double>(d.actions.begin(), d.actions.end());
}

// |a - b| within `rel` of |b| (or of 1 near zero).
void ExpectClose(double a, double b, double rel, const std::string& what) {
  EXPECT_LE(std::abs(a - b), rel * std::max(1.0, std::abs(b))) << what << ": " << a << " vs " << b;
}

class RegressionReferenceTest : public ::testing::TestWithParam<std::string> {};

TEST_P(RegressionReferenceTest, TreesMatchScikitLearnNodeForNodeAtDepthsOneToFour) {
  const nlohmann::json ref = Reference(GetParam());
  const data::ContinuousDataset d = Load(GetParam());
  ASSERT_EQ(d.size(), ref["n"].get<int>());
  for (int depth = 1; depth <= 4; ++depth) {
    SCOPED_TRACE(depth);
    const nlohmann::json& r = ref["trees"][std::to_string(depth)];
    CartOptions options = RegressionCartDefaults();
    options.max_depth = depth;
    auto tree = FitCart(d, options);
    ASSERT_TRUE(tree.ok()) << tree.status();
    const nlohmann::json& nodes = r["nodes"];
    ASSERT_EQ(tree->nodes().size(), nodes["feature"].size());
    for (size_t i = 0; i < tree->nodes().size(); ++i) {
      SCOPED_TRACE(i);
      const TreeNode& n = tree->nodes()[i];
      const int feature = nodes["feature"][i].get<int>();
      EXPECT_EQ(n.feature, feature < 0 ? -1 : feature);
      // Thresholds are midpoints of float32 values: exact.
      if (feature >= 0) {
        EXPECT_EQ(n.threshold, nodes["threshold"][i].get<double>());
      }
      EXPECT_EQ(n.left, nodes["left"][i].get<int>());
      EXPECT_EQ(n.right, nodes["right"][i].get<int>());
      EXPECT_EQ(n.samples, nodes["n_node_samples"][i].get<int>());
      EXPECT_EQ(n.weighted_samples, nodes["n_node_samples"][i].get<double>());
      // The rows are summed in scikit-learn's order (its sort and partition): bit for bit.
      EXPECT_EQ(n.value[0], nodes["value"][i].get<double>());
      EXPECT_EQ(n.impurity, nodes["impurity"][i].get<double>());
    }
    EXPECT_EQ(tree->num_leaves(), r["n_leaves"].get<int>());
    EXPECT_EQ(tree->depth(), r["depth"].get<int>());
    std::vector<double> predictions;
    for (int i = 0; i < d.size(); ++i) predictions.push_back(tree->Predict(d.row(i))[0]);
    ExpectClose(RSquared(Targets(d), predictions, 1), r["r2"].get<double>(), 1e-10, "r2");
    const std::vector<double> importances = tree->FeatureImportances();
    const auto want = r["feature_importances"].get<std::vector<double>>();
    ASSERT_EQ(importances.size(), want.size());
    for (size_t f = 0; f < want.size(); ++f) ExpectClose(importances[f], want[f], 1e-10, "imp");
    EXPECT_EQ(explain::TreeRulesText(*tree, 6), r["export_text"].get<std::string>());
  }
}

TEST_P(RegressionReferenceTest, LinearAndRidgeMatchScikitLearn) {
  const nlohmann::json ref = Reference(GetParam());
  const data::ContinuousDataset d = Load(GetParam());
  for (const auto& [key, alpha] : {std::pair<std::string, double>{"linear_regression", 0.0},
                                   std::pair<std::string, double>{"ridge_alpha_1", 1.0}}) {
    SCOPED_TRACE(key);
    const nlohmann::json& r = ref[key];
    LinearRegressionOptions options;
    options.alpha = alpha;
    auto fit = FitLinearRegression(d, options);
    ASSERT_TRUE(fit.ok()) << fit.status();
    const auto coef = r["coef"].get<std::vector<double>>();
    ASSERT_EQ(fit->coef().size(), coef.size());
    for (size_t j = 0; j < coef.size(); ++j) {
      EXPECT_LE(std::abs(fit->coef()[j] - coef[j]), 1e-9 * std::abs(coef[j])) << j;
    }
    const double intercept = r["intercept"].get<double>();
    EXPECT_LE(std::abs(fit->intercept()[0] - intercept), 1e-9 * std::abs(intercept));
    std::vector<double> predictions(d.size());
    for (int i = 0; i < d.size(); ++i) fit->Predict(d.row(i), {&predictions[i], 1});
    ExpectClose(RSquared(Targets(d), predictions, 1), r["r2"].get<double>(), 1e-9, "r2");
  }
}

INSTANTIATE_TEST_SUITE_P(Reference, RegressionReferenceTest,
                         ::testing::Values("Pendulum-v1", "MountainCarContinuous-v0"),
                         xrl::testing::EnvParamName);

}  // namespace
}  // namespace xrl::students
