// Oblique decision trees: the one Tree (core/students/tree.h) whose splits may test a weighted sum
// of up to k features, `w . x <= t`, fitted by imitation. One learner for both action kinds, the
// criterion a parameter as in CART: classification leaves (Gini, entropy) for discrete actions,
// regression leaves (squared error) for continuous ones.
#ifndef XRL_CORE_STUDENTS_OBLIQUE_TREE_H_
#define XRL_CORE_STUDENTS_OBLIQUE_TREE_H_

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

// The one home of every oblique-tree option and its range.
struct ObliqueOptions {
  // Deepest split level (the root is depth 0, so at most 2^max_depth leaves). Range 1..8.
  int max_depth = 3;
  // Features one split may read, 1..4 (default 2). 1 is CART exactly: FitObliqueTree then
  // returns FitCart's tree with random_state = seed.
  int max_split_features = 2;
  // Every child keeps at least this many samples. Range 1..1e9 (default 1).
  int min_samples_leaf = 1;
  // "gini" or "entropy" (log base 2) for discrete actions; "squared_error" for continuous ones.
  std::string criterion = "gini";
  // Decides between equally good splits: with max_split_features 1, CART's random_state; above,
  // the order in which each node tries its candidate feature sets (0: single features in index
  // order, then pairs in lexicographic order, ...; another seed shuffles each size's sets).
  // 0..4294967295 (default 0).
  int64_t seed = 0;
  // Round each oblique split's weights and threshold to the fewest significant digits that route
  // every training row as before (RoundObliqueSplits), so the printed rule is the model.
  bool round_splits = true;

  // The ranges above and a known criterion. InvalidArgumentError naming the field otherwise.
  absl::Status Validate() const;
  // Validate(), and that the criterion suits the action space.
  template <rl::ActionSpace Space>
  absl::Status ValidateFor() const;
  bool operator==(const ObliqueOptions&) const = default;
};

// The default options of a regression tree (criterion "squared_error").
ObliqueOptions RegressionObliqueDefaults();

nlohmann::json ToJson(const ObliqueOptions& o);
// Overrides the fields present (ToJson's keys); an unknown key or a wrong type is an
// InvalidArgumentError naming the key, and leaves *o unchanged. Ranges: Validate().
absl::Status ApplyJson(const nlohmann::json& j, ObliqueOptions* o);

// Fits an oblique tree to (observations, actions) by imitation. `options` must suit the
// dataset's action space; `weights` is empty (all 1) or one finite, non-negative weight per row
// (data::ValidateWeights). `cancel` (optional, not owned) is polled once per candidate feature set
// of each node: CancelledError once set.
//
// Nodes are grown depth first, left child first (children after their parent). At each node
// (with at least 2 * min_samples_leaf samples and impurity above DBL_EPSILON), candidate splits:
//   - every single feature, thresholds halfway between consecutive distinct float32 values as
//     CART places them (an axis-aligned split);
//   - for every set of 2..max_split_features features, after standardising them on the node's
//     rows (weighted mean and standard deviation; sets with a constant feature are skipped):
//     classification: one Fisher discriminant direction per class against the rest (one for two
//     classes); regression: the least-squares direction of each action component. Each
//     direction's projection is scanned as CART scans a feature (thresholds halfway between
//     consecutive distinct projections, min_samples_leaf on both sides, no zero-weight side).
//   - the best oblique candidate is then refined by a deterministic coordinate search on its
//     standardised direction (steps 0.4, 0.2, 0.1, 0.05, 0.025), each move kept when it lowers
//     the children's weighted impurity.
// The split kept is the one with the lowest children's weighted impurity (first in the candidate
// order among equals, single features first), made only if it lowers the node's weighted
// impurity by more than 1e-12 of its weight. An oblique split's weights are in the features' own
// units, ascending feature order, scaled so that the largest |weight| is +1 (tree_node.h).
// Same data, options and weights: the same tree, bit for bit.
template <rl::ActionSpace Space>
absl::StatusOr<Tree<Space>> FitObliqueTree(const data::DatasetOf<Space>& data,
                                           const ObliqueOptions& options,
                                           std::span<const double> weights = {},
                                           const util::CancelToken* cancel = nullptr);

extern template absl::StatusOr<Tree<rl::Discrete>> FitObliqueTree(
    const data::DatasetOf<rl::Discrete>&, const ObliqueOptions&, std::span<const double>,
    const util::CancelToken*);
extern template absl::StatusOr<Tree<rl::Box>> FitObliqueTree(const data::DatasetOf<rl::Box>&,
                                                             const ObliqueOptions&,
                                                             std::span<const double>,
                                                             const util::CancelToken*);

}  // namespace xrl::students

#endif  // XRL_CORE_STUDENTS_OBLIQUE_TREE_H_
