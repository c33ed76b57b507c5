#include "core/students/tree_node.h"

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

}  // namespace xrl::students
