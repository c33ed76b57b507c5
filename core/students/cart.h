// CART tree learner with scikit-learn's DecisionTreeClassifier (criterion "gini" or "entropy")
// and DecisionTreeRegressor (criterion "squared_error") semantics: one learner for both action
// kinds, the criterion a parameter.
#ifndef XRL_CORE_STUDENTS_CART_H_
#define XRL_CORE_STUDENTS_CART_H_

#include <cstdint>
#include <nlohmann/json.hpp>
#include <span>
#include <string>

#include "absl/status/statusor.h"
#include "core/data/dataset.h"
#include "core/rl/action_space.h"
#include "core/students/tree.h"
#include "core/util/cancel_token.h"

namespace xrl::students {

// The one home of every CART option and its range.
struct CartOptions {
  // Deepest split level: the root is depth 0, so a tree of max_depth d has at most 2^d leaves.
  // Range 1..32 (the paper uses 1..4).
  int max_depth = 3;
  // A node with fewer samples is not split. Range 2..1e9 (scikit-learn's default 2).
  int min_samples_split = 2;
  // Every child keeps at least this many samples. Range 1..1e9 (default 1).
  int min_samples_leaf = 1;
  // "gini" or "entropy" (log base 2) for discrete actions; "squared_error" for continuous ones.
  std::string criterion = "gini";
  // Collapse splits whose subtrees predict one action everywhere (predictions unchanged).
  // Discrete actions only.
  bool merge_same_action_leaves = false;
  // scikit-learn's random_state: the seed of the order in which each node's features are tried,
  // which decides between equally good splits. 0..4294967295 (default 0, the trees of
  // DecisionTreeClassifier / DecisionTreeRegressor(random_state=0)).
  int64_t random_state = 0;

  // The ranges above and a known criterion name. InvalidArgumentError naming the field otherwise.
  absl::Status Validate() const;
  // Validate(), and that the criterion and merge_same_action_leaves suit the action space.
  template <rl::ActionSpace Space>
  absl::Status ValidateFor() const;
  bool operator==(const CartOptions&) const = default;
};

// The default options of a regression tree (criterion "squared_error").
CartOptions RegressionCartDefaults();

nlohmann::json ToJson(const CartOptions& o);
// Overrides the fields present (ToJson's keys); an unknown key or a wrong type is an
// InvalidArgumentError naming the key, and leaves *o unchanged. Ranges: Validate().
absl::Status ApplyJson(const nlohmann::json& j, CartOptions* o);

// Fits a tree to (observations, actions): a classification tree to a discrete-action dataset, a
// regression tree (one output per action component) to a continuous-action one.
// `options` must suit the dataset's action space (CartOptions::ValidateFor). `weights` is empty
// (all 1) or one finite, non-negative weight per row (data::ValidateWeights: InvalidArgumentError
// naming the row otherwise); candidate splits leaving zero weight on a side are skipped.
//
// Both kinds: the best split over all features; thresholds halfway between consecutive distinct
// sorted float32 values (values closer than 1e-7 count as equal, as in scikit-learn); nodes with
// impurity <= DBL_EPSILON stay leaves. Ties are broken as scikit-learn 1.2 breaks them: each node
// tries its features in the order FeatureOrder draws from `random_state` (nodes depth first, left
// child first) and keeps the first strictly better split, the lower threshold within a feature.
// `cancel` (optional, not owned) is polled once per feature of each node (and of the initial sort):
// CancelledError once it is set.
//
// Classification: node value = weighted class counts, impurity Gini or entropy; a split is made
// only if it lowers the weighted impurity (beyond rounding); classes absent from the data get
// zero counts. With unit weights (or weights whose sums are exact, such as integers) the tree is
// scikit-learn's node for node, except where scikit-learn would make a split that leaves the
// impurity unchanged.
// Regression: scikit-learn's arithmetic: node value = weighted mean target, impurity = weighted
// mean squared error (sum of w y^2 / W - mean^2, averaged over outputs), splits ranked by
// sum_left^2 / W_left + sum_right^2 / W_right with the running sums updated as scikit-learn
// updates them, the best split taken unless the impurity decrease is below -DBL_EPSILON; the
// node's rows sorted (SplitSort) and partitioned as scikit-learn's splitter does, so the sums are
// added in its order and the tree is scikit-learn's node for node, bit for bit (scikit-learn drops
// zero-weight rows instead of skipping zero-weight sides: with such rows the trees may differ).
absl::StatusOr<DecisionTree> FitCart(const data::Dataset& data, const CartOptions& options,
                                     std::span<const double> weights = {},
                                     const util::CancelToken* cancel = nullptr);
absl::StatusOr<RegressionTree> FitCart(const data::ContinuousDataset& data,
                                       const CartOptions& options,
                                       std::span<const double> weights = {},
                                       const util::CancelToken* cancel = nullptr);

}  // namespace xrl::students

#endif  // XRL_CORE_STUDENTS_CART_H_
