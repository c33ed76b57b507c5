// The decision-making part of a DecisionTree (split features, thresholds, children, leaf actions)
// as a small mutable value: what the tuners change, and what their tight evaluation loops read.
#ifndef XRL_CORE_TUNE_COMPACT_TREE_H_
#define XRL_CORE_TUNE_COMPACT_TREE_H_

#include <span>
#include <string>
#include <vector>

#include "core/students/tree.h"

namespace xrl::tune {

struct CompactNode {
  int feature = -1;        // split feature, or -1 for a leaf
  double threshold = 0.0;  // x[feature] <= threshold (float32 x compared as double) goes left
  int left = -1;
  int right = -1;
  int action = 0;  // a leaf's action
  bool is_leaf() const { return feature < 0; }
  bool operator==(const CompactNode&) const = default;
};

// Invariant (as DecisionTree's): nodes[0] is the root; children have larger indices than their
// parent. Act and Leaf allocate nothing.
struct CompactTree {
  std::vector<CompactNode> nodes;

  // The structure and actions of `tree`; its statistics (samples, value, impurity) are dropped.
  static CompactTree From(const students::DecisionTree& tree);

  int Leaf(std::span<const float> obs) const {
    int i = 0;
    while (nodes[i].feature >= 0) {
      const CompactNode& n = nodes[i];
      i = static_cast<double>(obs[n.feature]) <= n.threshold ? n.left : n.right;
    }
    return i;
  }
  int Act(std::span<const float> obs) const { return nodes[Leaf(obs)].action; }

  // The nodes reachable from the root, renumbered in preorder (so the invariant holds).
  CompactTree Reachable() const;
  // A DecisionTree of `env_id` with these decisions; statistics are placeholders: samples 0,
  // value 1 at a leaf's action (so ToJson/FromJson keep it), 0 elsewhere. Precondition: the
  // features and actions fit obs_dim and num_actions.
  students::DecisionTree ToDecisionTree(const std::string& env_id, int obs_dim,
                                        int num_actions) const;

  // Node indices of the splits / of the leaves, ascending.
  std::vector<int> Splits() const;
  std::vector<int> Leaves() const;
  bool operator==(const CompactTree&) const = default;
};

}  // namespace xrl::tune

#endif  // XRL_CORE_TUNE_COMPACT_TREE_H_
