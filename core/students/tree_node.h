// One node of a fitted tree (classification or regression), stored flat: children are indices
// into the tree's node vector (see core/students/tree.h).
#ifndef XRL_CORE_STUDENTS_TREE_NODE_H_
#define XRL_CORE_STUDENTS_TREE_NODE_H_

#include <span>
#include <vector>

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
  // The criterion's impurity at the node (Gini, entropy, or the mean squared error).
  double impurity = 0.0;
  // Classification: the weighted class counts of the training samples at the node (num_actions
  // entries). Regression: the weighted mean target per action component (action_dim entries).
  std::vector<double> value;
  // Classification: argmax of value, ties to the lowest class, the prediction of a leaf.
  // Regression: unused, 0.
  int action = 0;

  bool is_leaf() const { return feature < 0; }
  bool operator==(const TreeNode&) const = default;
};

// Index of the leaf `obs` reaches in the flat tree `nodes` (root 0; x[feature] <= threshold goes
// left, compared as double), and the node indices from the root to it.
int LeafOf(std::span<const TreeNode> nodes, std::span<const float> obs);
std::vector<int> PathOf(std::span<const TreeNode> nodes, std::span<const float> obs);

}  // namespace xrl::students

#endif  // XRL_CORE_STUDENTS_TREE_NODE_H_
