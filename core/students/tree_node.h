// One node of a fitted tree (classification or regression), stored flat: children are indices
// into the tree's node vector (see core/students/tree.h).
#ifndef XRL_CORE_STUDENTS_TREE_NODE_H_
#define XRL_CORE_STUDENTS_TREE_NODE_H_

#include <span>
#include <vector>

namespace xrl::students {

// A split is axis-aligned (x[feature] <= threshold) or oblique (sum_i split_weights[i] *
// x[split_features[i]] <= threshold); a leaf has feature -1.
struct TreeNode {
  // Split feature index, or -1 for a leaf. For an oblique split: split_features[0].
  int feature = -1;
  // A sample goes to `left` when x[feature] <= threshold (axis-aligned) or when the weighted sum
  // below is <= threshold (oblique); float32 x compared as double.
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
  // Oblique splits only (both empty for an axis-aligned split and for a leaf): the features the
  // test reads, distinct and ascending, and their weights in the features' own units (finite,
  // equal lengths >= 2). The sum is taken in double, in this order. (Last, so that positional
  // initialisers of the fields above stay valid.)
  std::vector<int> split_features = {};
  std::vector<double> split_weights = {};

  bool is_leaf() const { return feature < 0; }
  bool is_oblique() const { return !split_weights.empty(); }
  bool operator==(const TreeNode&) const = default;
};

// The projection a split tests: x[feature], or the oblique weighted sum (double, in order).
double SplitValue(const TreeNode& split, std::span<const float> obs);
// Whether `obs` goes to the split's left child: SplitValue <= threshold.
inline bool GoesLeft(const TreeNode& split, std::span<const float> obs) {
  return SplitValue(split, obs) <= split.threshold;
}

// Index of the leaf `obs` reaches in the flat tree `nodes` (root 0; x[feature] <= threshold goes
// left, compared as double; oblique splits by GoesLeft), and the node indices from the root to it.
int LeafOf(std::span<const TreeNode> nodes, std::span<const float> obs);
std::vector<int> PathOf(std::span<const TreeNode> nodes, std::span<const float> obs);

}  // namespace xrl::students

#endif  // XRL_CORE_STUDENTS_TREE_NODE_H_
