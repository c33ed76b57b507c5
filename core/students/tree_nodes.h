// Operations on a flat tree (TreeNode vector, root 0, children after parents) shared by the
// classification tree (DecisionTree) and the regression tree (RegressionTree).
#ifndef XRL_CORE_STUDENTS_TREE_NODES_H_
#define XRL_CORE_STUDENTS_TREE_NODES_H_

#include <span>
#include <vector>

#include "core/students/decision_tree.h"

namespace xrl::students {

// Index of the leaf `obs` reaches (x[feature] <= threshold goes left, compared as double).
int LeafOf(std::span<const TreeNode> nodes, std::span<const float> obs);
// Node indices from the root to that leaf.
std::vector<int> PathOf(std::span<const TreeNode> nodes, std::span<const float> obs);
// Deepest leaf's depth (a single leaf has depth 0) and the number of leaves.
int TreeDepth(std::span<const TreeNode> nodes);
int CountLeaves(std::span<const TreeNode> nodes);
// scikit-learn's feature_importances_: per feature, the sum over its splits of
// w * impurity - w_left * impurity_left - w_right * impurity_right, normalised to sum to 1 (all
// zeros when no split lowers the impurity).
std::vector<double> TreeFeatureImportances(std::span<const TreeNode> nodes, int num_features);

}  // namespace xrl::students

#endif  // XRL_CORE_STUDENTS_TREE_NODES_H_
