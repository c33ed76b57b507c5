#include "core/tune/compact_tree.h"

namespace xrl::tune {

CompactTree CompactTree::From(const students::DecisionTree& tree) {
  CompactTree t;
  t.nodes.reserve(tree.nodes().size());
  for (const students::TreeNode& n : tree.nodes()) {
    t.nodes.push_back({n.feature, n.threshold, n.left, n.right, n.action});
  }
  return t;
}

CompactTree CompactTree::Reachable() const {
  CompactTree out;
  // Preorder with an explicit stack of (old index, parent's new index, is left child).
  struct Pending {
    int node;
    int parent;
    bool left;
  };
  std::vector<Pending> stack = {{0, -1, false}};
  while (!stack.empty()) {
    const Pending p = stack.back();
    stack.pop_back();
    const int index = static_cast<int>(out.nodes.size());
    out.nodes.push_back(nodes[p.node]);
    if (p.parent >= 0) (p.left ? out.nodes[p.parent].left : out.nodes[p.parent].right) = index;
    if (nodes[p.node].feature >= 0) {
      stack.push_back({nodes[p.node].right, index, false});
      stack.push_back({nodes[p.node].left, index, true});
    } else {
      out.nodes.back().left = out.nodes.back().right = -1;
      out.nodes.back().threshold = 0.0;
    }
  }
  return out;
}

students::DecisionTree CompactTree::ToDecisionTree(const std::string& env_id, int obs_dim,
                                                   int num_actions) const {
  std::vector<students::TreeNode> out(nodes.size());
  for (size_t i = 0; i < nodes.size(); ++i) {
    students::TreeNode& n = out[i];
    n.feature = nodes[i].feature;
    n.threshold = nodes[i].threshold;
    n.left = nodes[i].left;
    n.right = nodes[i].right;
    n.value.assign(num_actions, 0.0);
    if (n.feature < 0) {
      n.action = nodes[i].action;
      n.value[n.action] = 1.0;
    }
  }
  return students::DecisionTree(env_id, obs_dim, num_actions, std::move(out));
}

std::vector<int> CompactTree::Splits() const {
  std::vector<int> out;
  for (int i = 0; i < static_cast<int>(nodes.size()); ++i) {
    if (nodes[i].feature >= 0) out.push_back(i);
  }
  return out;
}

std::vector<int> CompactTree::Leaves() const {
  std::vector<int> out;
  for (int i = 0; i < static_cast<int>(nodes.size()); ++i) {
    if (nodes[i].feature < 0) out.push_back(i);
  }
  return out;
}

}  // namespace xrl::tune
