// A fitted tree, one type for both action kinds (as xgboost keeps one RegTree): a flat vector of
// TreeNode with integer child indices, root 0. What differs between the kinds is what a leaf
// holds and how it acts, named by the action-space parameter:
//   Tree<rl::Discrete> (DecisionTree): leaves hold weighted class counts, Act is their argmax;
//     criterion "gini" or "entropy"; saved as "xrl.decision_tree".
//   Tree<rl::Box> (RegressionTree): leaves hold the mean target per action component, Act is
//     that value rounded to float32 and clipped to the action box; criterion "squared_error";
//     saved as "xrl.regression_tree".
#ifndef XRL_CORE_STUDENTS_TREE_H_
#define XRL_CORE_STUDENTS_TREE_H_

#include <concepts>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "core/rl/action_space.h"
#include "core/students/tree_node.h"

namespace xrl::students {

template <rl::ActionSpace Space>
class Tree;

namespace internal {

// The policy interface of Tree<Space> (Space::Policy), implemented from the tree's leaves.
template <typename Space>
class TreePolicy;

template <>
class TreePolicy<rl::Discrete> : public rl::Policy {
 public:
  int num_actions() const override;
  int Act(std::span<const float> obs) const override;
  // The leaf's class distribution, normalised.
  void ActionProbabilities(std::span<const float> obs, std::span<double> probs) const override;

 private:
  const Tree<rl::Discrete>& self() const;
};

template <>
class TreePolicy<rl::Box> : public rl::ContinuousPolicy {
 public:
  int action_dim() const override;
  // The leaf's value, rounded to float32 and clipped to the action box.
  void Act(std::span<const float> obs, std::span<float> action) const override;

 private:
  const Tree<rl::Box>& self() const;
};

}  // namespace internal

// Immutable after construction; thread-safe const methods.
// Invariant: nodes_[0] is the root; children have larger indices than their parent; every node's
// value has num_outputs() entries.
template <rl::ActionSpace Space>
class Tree final : public internal::TreePolicy<Space> {
 public:
  // The saved form's version: 1, or 2 for a tree with oblique splits (which adds their arrays).
  static constexpr int kFormatVersion = 1;
  static constexpr int kObliqueFormatVersion = 2;
  static constexpr bool kRegression = Space::kContinuous;

  // A classification tree over `num_actions` classes; criterion "gini" or "entropy".
  Tree(std::string env_id, int obs_dim, int num_actions, std::vector<TreeNode> nodes,
       std::string criterion = "gini") requires(!Space::kContinuous);
  // A regression tree; `low`/`high`: the action box Act clips to (action_dim entries each).
  Tree(std::string env_id, int obs_dim, std::vector<float> low, std::vector<float> high,
       std::vector<TreeNode> nodes) requires(Space::kContinuous);

  const std::string& env_id() const override { return env_id_; }
  int obs_dim() const override { return obs_dim_; }
  // Entries of every node's value: the number of classes, or of action components.
  int num_outputs() const { return num_outputs_; }
  // "gini", "entropy" or "squared_error".
  const std::string& criterion() const { return criterion_; }
  // Regression: the action box (empty for a classification tree).
  const std::vector<float>& action_low() const { return low_; }
  const std::vector<float>& action_high() const { return high_; }

  // LeafOf and PathOf (tree_node.h) of this tree.
  int Leaf(std::span<const float> obs) const;
  std::vector<int> Path(std::span<const float> obs) const;
  // The reached leaf's value as fitted (double, unclipped): scikit-learn's predict.
  std::span<const double> Predict(std::span<const float> obs) const requires(Space::kContinuous) {
    return nodes_[Leaf(obs)].value;
  }

  const std::vector<TreeNode>& nodes() const { return nodes_; }
  // Deepest leaf's depth (a single leaf has depth 0) and the number of leaves.
  int depth() const;
  int num_leaves() const;
  // Whether any split is oblique (TreeNode::is_oblique). Exports and explanations written for
  // axis-aligned splits refuse such a tree.
  bool has_oblique_splits() const;
  // scikit-learn's feature_importances_: per feature, the sum over its splits of
  // w * impurity - w_left * impurity_left - w_right * impurity_right, normalised to sum to 1 (all
  // zeros when no split lowers the impurity). An oblique split's decrease is shared equally by
  // the features it reads.
  std::vector<double> FeatureImportances() const;

  // The same predictions with every split whose two subtrees predict one action everywhere
  // collapsed into a leaf, repeatedly; the merged leaf keeps the split node's statistics.
  Tree MergeSameActionLeaves() const requires(!Space::kContinuous);

  bool Equal(const Tree& other) const;

  // Versioned flat form, arrays indexed by node: {"format", "version", "env_id", "obs_dim",
  // "nodes": {"feature": [..], "threshold": [..], "left", "right", "samples",
  // "weighted_samples", "impurity", "value": [[..]..]}} plus, for "xrl.decision_tree",
  // "num_actions" and "criterion", and for "xrl.regression_tree", "action_low" and
  // "action_high". A tree with oblique splits is version 2 and its "nodes" add "split_features"
  // and "split_weights" ([] for a leaf or an axis-aligned split).
  nlohmann::json ToJson() const;
  // Checks the structure (child indices after their parent, in range; features in range; value
  // sizes; finite values) and that env_id is a registered environment of this kind and size.
  static absl::StatusOr<Tree> FromJson(const nlohmann::json& j);

 private:
  std::string env_id_;
  int obs_dim_;
  int num_outputs_;
  std::vector<float> low_;
  std::vector<float> high_;
  std::vector<TreeNode> nodes_;
  std::string criterion_;
};

using DecisionTree = Tree<rl::Discrete>;
using RegressionTree = Tree<rl::Box>;

extern template class Tree<rl::Discrete>;
extern template class Tree<rl::Box>;

}  // namespace xrl::students

#endif  // XRL_CORE_STUDENTS_TREE_H_
