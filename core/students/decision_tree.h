// A fitted classification tree: a flat vector of nodes with integer child indices (root 0).
#ifndef XRL_CORE_STUDENTS_DECISION_TREE_H_
#define XRL_CORE_STUDENTS_DECISION_TREE_H_

#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "core/rl/policy.h"

namespace xrl::students {

struct TreeNode {
  // Split feature index, or -1 for a leaf.
  int feature = -1;
  // A sample goes to `left` when x[feature] <= threshold (float32 x compared as double).
  double threshold = 0.0;
  int left = -1;
  int right = -1;
  // Training samples reaching the node (unweighted) and their total weight.
  int samples = 0;
  double weighted_samples = 0.0;
  double impurity = 0.0;
  // Weighted class counts of the training samples at the node (num_actions entries).
  std::vector<double> value;
  // argmax of value, ties to the lowest class: the prediction of a leaf.
  int action = 0;

  bool is_leaf() const { return feature < 0; }
  bool operator==(const TreeNode&) const = default;
};

// Immutable after construction; thread-safe const methods.
// Invariant: nodes_[0] is the root; children have larger indices than their parent.
class DecisionTree final : public rl::Policy {
 public:
  static constexpr int kFormatVersion = 1;

  DecisionTree(std::string env_id, int obs_dim, int num_actions, std::vector<TreeNode> nodes,
               std::string criterion = "gini");

  const std::string& env_id() const override { return env_id_; }
  int obs_dim() const override { return obs_dim_; }
  int num_actions() const override { return num_actions_; }
  int Act(std::span<const float> obs) const override { return nodes_[Leaf(obs)].action; }
  // The leaf's class distribution, normalised.
  void ActionProbabilities(std::span<const float> obs, std::span<double> probs) const override;

  // Index of the leaf `obs` reaches, and the node indices from the root to it.
  int Leaf(std::span<const float> obs) const;
  std::vector<int> Path(std::span<const float> obs) const;

  const std::vector<TreeNode>& nodes() const { return nodes_; }
  const std::string& criterion() const { return criterion_; }
  int depth() const;
  int num_leaves() const;
  // scikit-learn's feature_importances_: total weighted impurity decrease per feature,
  // normalised to sum to 1 (all zeros for a single leaf).
  std::vector<double> FeatureImportances() const;

  // The same predictions with every split whose two subtrees predict one action everywhere
  // collapsed into a leaf, repeatedly; the merged leaf keeps the split node's statistics.
  DecisionTree MergeSameActionLeaves() const;

  bool Equal(const DecisionTree& other) const;

  // Versioned flat form: {"format": "xrl.decision_tree", "version", "env_id", "obs_dim",
  // "num_actions", "criterion", "nodes": {"feature": [..], "threshold": [..], "left", "right",
  // "samples", "weighted_samples", "impurity", "value": [[..]..]}} (arrays indexed by node).
  nlohmann::json ToJson() const;
  static absl::StatusOr<DecisionTree> FromJson(const nlohmann::json& j);

 private:
  std::string env_id_;
  int obs_dim_;
  int num_actions_;
  std::vector<TreeNode> nodes_;
  std::string criterion_;
};

}  // namespace xrl::students

#endif  // XRL_CORE_STUDENTS_DECISION_TREE_H_
