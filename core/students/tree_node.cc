#include "core/students/tree_node.h"

namespace xrl::students {

double SplitValue(const TreeNode& split, std::span<const float> obs) {
  if (split.split_weights.empty()) return static_cast<double>(obs[split.feature]);
  double sum = 0.0;
  for (size_t i = 0; i < split.split_weights.size(); ++i) {
    sum += split.split_weights[i] * static_cast<double>(obs[split.split_features[i]]);
  }
  return sum;
}

int LeafOf(std::span<const TreeNode> nodes, std::span<const float> obs) {
  int i = 0;
  while (!nodes[i].is_leaf()) {
    const TreeNode& n = nodes[i];
    i = GoesLeft(n, obs) ? n.left : n.right;
  }
  return i;
}

std::vector<int> PathOf(std::span<const TreeNode> nodes, std::span<const float> obs) {
  std::vector<int> path = {0};
  int i = 0;
  while (!nodes[i].is_leaf()) {
    const TreeNode& n = nodes[i];
    i = GoesLeft(n, obs) ? n.left : n.right;
    path.push_back(i);
  }
  return path;
}

}  // namespace xrl::students
