// CART classification-tree learner with scikit-learn's DecisionTreeClassifier semantics.
#ifndef XRL_CORE_STUDENTS_CART_H_
#define XRL_CORE_STUDENTS_CART_H_

#include <nlohmann/json.hpp>
#include <span>
#include <string>

#include "absl/status/statusor.h"
#include "core/data/dataset.h"
#include "core/students/decision_tree.h"
#include "core/util/cancel_token.h"

namespace xrl::students {

struct CartOptions {
  // Deepest split level: the root is depth 0, so a tree of max_depth d has at most 2^d leaves.
  // Range 1..32 (the paper uses 1..4).
  int max_depth = 3;
  // A node with fewer samples is not split. Range 2..1e9 (scikit-learn's default 2).
  int min_samples_split = 2;
  // Every child keeps at least this many samples. Range 1..1e9 (default 1).
  int min_samples_leaf = 1;
  // "gini" or "entropy" (log base 2).
  std::string criterion = "gini";
  // Collapse splits whose subtrees predict one action everywhere (predictions unchanged).
  bool merge_same_action_leaves = false;

  absl::Status Validate() const;
  bool operator==(const CartOptions&) const = default;
};

nlohmann::json ToJson(const CartOptions& o);
// Overrides the fields present (ToJson's keys); an unknown key or a wrong type is an
// InvalidArgumentError naming the key, and leaves *o unchanged. Ranges: Validate().
absl::Status ApplyJson(const nlohmann::json& j, CartOptions* o);

// Fits a tree to (observations, actions). `weights` is empty (all 1) or one finite, non-negative
// weight per row (data::ValidateWeights: InvalidArgumentError naming the row otherwise). Best
// split over all features; thresholds halfway between consecutive distinct sorted values (values
// closer than 1e-7 count as equal, as in scikit-learn); a split is made only if it lowers the
// weighted impurity; ties between splits go to the lower feature index, then the lower threshold.
// Classes absent from the data simply get zero counts. `cancel` (optional, not owned) is polled
// once per feature of each node and of the initial sort: CancelledError once it is set.
absl::StatusOr<DecisionTree> FitCart(const data::Dataset& data, const CartOptions& options,
                                     std::span<const double> weights = {},
                                     const util::CancelToken* cancel = nullptr);

}  // namespace xrl::students

#endif  // XRL_CORE_STUDENTS_CART_H_
