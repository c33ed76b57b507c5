// Regions of a tree's observation space: each leaf as a box, region queries ("Pole Angle>0.1")
// and exact answers to "does the tree ever choose this action in this box?".
//
// Float32 rule: observations are finite float32 values compared as doubles, as DecisionTree::Leaf
// compares them. A box "contains a point" only if it contains a finite float32 observation that
// also lies in the environment's observation space (the registry's closed bounds [low, high]).
#ifndef XRL_CORE_EXPLAIN_REGIONS_H_
#define XRL_CORE_EXPLAIN_REGIONS_H_

#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "absl/status/statusor.h"
#include "core/data/dataset.h"
#include "core/students/tree.h"

namespace xrl::explain {

// x is inside when lower[j] < x[j] <= upper[j] for every feature j: open below, closed above, the
// half-open interval a tree's `x <= threshold goes left` rule gives its leaves. Bounds may be
// -inf / +inf (no bound). Invariant: lower.size() == upper.size(), no NaN.
struct Box {
  std::vector<double> lower;
  std::vector<double> upper;

  // (-inf, +inf] in every one of `dim` features.
  static Box Unbounded(int dim);
  int dim() const { return static_cast<int>(lower.size()); }
  // False also when x has the wrong length.
  bool Contains(std::span<const float> x) const;
  bool operator==(const Box&) const = default;
};

// The finite float32 values v with lower < v <= upper and low <= v <= high, as [first, last];
// nullopt when there is none (low/high: a space's closed bounds, possibly infinite).
std::optional<std::pair<float, float>> FloatRange(double lower, double upper, float low,
                                                  float high);

struct LeafBox {
  int node = 0;  // the leaf's node index
  Box box;       // the observations that reach it (unclipped: infinite where no split bounds it)
};

// Every leaf of `tree`, ascending node index. Leaf(x) == node exactly when box.Contains(x).
// Precondition: no NaN threshold (FitCart and DecisionTree::FromJson give finite ones).
std::vector<LeafBox> LeafBoxes(const students::DecisionTree& tree);

// Parses comma-separated terms `NAME OP NUMBER` (spaces around each part ignored) into a box;
// NAME is a feature name of `env_id` exactly as the registry spells it, OP one of <, <=, >, >=
// and =. Each term is read for float32 observations and becomes an exact half-open bound:
// `x > t` is lower = t; `x <= t` is upper = t; `x < t` is upper = the largest float32 below t;
// `x >= t` is lower = that same float32; `x = t` pins x to float32(t), t rounded to nearest.
// Several terms on one feature intersect; a feature with no term is unbounded. An empty (or
// all-whitespace) query is the whole space. At most 4096 characters. InvalidArgumentError naming
// the term or feature for: a malformed term, an unknown name (the error lists the known names), a
// NaN number, `=` with a non-float32 number, and an empty box (some feature with lower >= upper,
// or with no float32 value in the observation space). InvalidArgumentError for an unknown env_id.
absl::StatusOr<Box> ParseRegionQuery(std::string_view env_id, std::string_view query);

// Teacher states that fall in a region: counts and their shares of all the dataset's rows (0
// when the dataset is empty).
struct RegionStates {
  int in_leaf = 0;            // rows reaching the leaf
  int in_leaf_and_query = 0;  // of those, rows inside the query box
  double share_in_leaf = 0.0;
  double share_in_leaf_and_query = 0.0;
};

struct Region {
  int leaf = 0;  // node index
  Box box;       // the leaf's box, as LeafBoxes
  int action = 0;
  std::string action_name;
  std::optional<RegionStates> states;  // set exactly when a dataset was given
};

// The leaves whose boxes share at least one observation (see the float32 rule) with `query`,
// ascending node index. `dataset` (optional, e.g. the teacher's visited states) must be of the
// tree's environment. InvalidArgumentError if query has the wrong dimension or a NaN bound, or
// the dataset does not match or fails Validate().
absl::StatusOr<std::vector<Region>> QueryRegions(const students::DecisionTree& tree,
                                                 const Box& query,
                                                 const data::Dataset* dataset = nullptr);

// An observation in `box` (float32 rule) for which tree.Act() == action, if any exists: the
// exact answer to "does the tree ever choose `action` in `box`?". The witness's features are
// the values nearest 0 inside its leaf's box ∩ `box` ∩ the space. InvalidArgumentError for a
// bad box (as QueryRegions) or an action out of range.
absl::StatusOr<std::optional<std::vector<float>>> FindActionWitness(
    const students::DecisionTree& tree, const Box& box, int action);
absl::StatusOr<bool> ChoosesAction(const students::DecisionTree& tree, const Box& box, int action);

}  // namespace xrl::explain

#endif  // XRL_CORE_EXPLAIN_REGIONS_H_
