// CART regression-tree learner with scikit-learn's DecisionTreeRegressor semantics (squared error).
#ifndef XRL_CORE_STUDENTS_REGRESSION_CART_H_
#define XRL_CORE_STUDENTS_REGRESSION_CART_H_

#include <nlohmann/json.hpp>
#include <span>

#include "absl/status/statusor.h"
#include "core/data/continuous_dataset.h"
#include "core/students/regression_tree.h"

namespace xrl::students {

struct RegressionCartOptions {
  // Deepest split level: the root is depth 0, so a tree of max_depth d has at most 2^d leaves.
  // Range 1..32.
  int max_depth = 3;
  // A node with fewer samples is not split. Range 2..1e9 (scikit-learn's default 2).
  int min_samples_split = 2;
  // Every child keeps at least this many samples. Range 1..1e9 (default 1).
  int min_samples_leaf = 1;

  absl::Status Validate() const;
  bool operator==(const RegressionCartOptions&) const = default;
};

nlohmann::json ToJson(const RegressionCartOptions& o);
// Overrides the fields present (ToJson's keys); an unknown key or a wrong type is an
// InvalidArgumentError naming the key, and leaves *o unchanged. Ranges: Validate().
absl::Status ApplyJson(const nlohmann::json& j, RegressionCartOptions* o);

// Fits a regression tree to (observations, actions), one output per action component, with
// scikit-learn's arithmetic: node value = weighted mean target, impurity = weighted mean squared
// error (sum of w y^2 / W - mean^2, averaged over outputs), splits ranked by
// sum_left^2 / W_left + sum_right^2 / W_right with the running sums updated as scikit-learn
// updates them, thresholds halfway between consecutive distinct float32 values (closer than 1e-7
// counts as equal), the best split taken unless the impurity decrease is below -DBL_EPSILON, nodes
// with impurity <= DBL_EPSILON left as leaves. Ties between splits go to the lower feature index,
// then the lower threshold (scikit-learn visits features in a random order). `weights` is empty
// (all 1) or one finite, non-negative weight per row; candidate splits leaving zero weight on a
// side are skipped.
absl::StatusOr<RegressionTree> FitRegressionCart(const data::ContinuousDataset& data,
                                                 const RegressionCartOptions& options,
                                                 std::span<const double> weights = {});

}  // namespace xrl::students

#endif  // XRL_CORE_STUDENTS_REGRESSION_CART_H_
