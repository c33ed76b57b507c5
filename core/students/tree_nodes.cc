#include "core/students/tree_nodes.h"

#include <algorithm>

namespace xrl::students {

int LeafOf(std::span<const TreeNode> nodes, std::span<const float> obs) {
  int i = 0;
  while (!nodes[i].is_leaf()) {
    const TreeNode& n = nodes[i];
    i = static_cast<double>(obs[n.feature]) <= n.threshold ? n.left : n.right;
  }
  return i;
}

std::vector<int> PathOf(std::span<const TreeNode> nodes, std::span<const float> obs) {
  std::vector<int> path = {0};
  int i = 0;
  while (!nodes[i].is_leaf()) {
    const TreeNode& n = nodes[i];
    i = static_cast<double>(obs[n.feature]) <= n.threshold ? n.left : n.right;
    path.push_back(i);
  }
  return path;
}

int TreeDepth(std::span<const TreeNode> nodes) {
  std::vector<int> d(nodes.size(), 0);
  int best = 0;
  for (size_t i = 0; i < nodes.size(); ++i) {
    if (nodes[i].is_leaf()) continue;
    d[nodes[i].left] = d[nodes[i].right] = d[i] + 1;
    best = std::max(best, d[i] + 1);
  }
  return best;
}

int CountLeaves(std::span<const TreeNode> nodes) {
  return static_cast<int>(
      std::count_if(nodes.begin(), nodes.end(), [](const TreeNode& n) { return n.is_leaf(); }));
}

std::vector<double> TreeFeatureImportances(std::span<const TreeNode> nodes, int num_features) {
  std::vector<double> importance(num_features, 0.0);
  for (const TreeNode& n : nodes) {
    if (n.is_leaf()) continue;
    const TreeNode& l = nodes[n.left];
    const TreeNode& r = nodes[n.right];
    importance[n.feature] += n.weighted_samples * n.impurity - l.weighted_samples * l.impurity -
                             r.weighted_samples * r.impurity;
  }
  double total = 0.0;
  for (double v : importance) total += v;
  if (total > 0.0) {
    for (double& v : importance) v /= total;
  }
  return importance;
}

}  // namespace xrl::students
