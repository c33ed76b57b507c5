// Human-readable forms of a decision tree, with the registry's feature and action names:
// nested rules JSON (xgboost-style dump keys), scikit-learn export_text-style text, and Graphviz
// DOT in the style of export_graphviz.
#ifndef XRL_CORE_EXPLAIN_TREE_EXPORT_H_
#define XRL_CORE_EXPLAIN_TREE_EXPORT_H_

#include <nlohmann/json.hpp>
#include <string>

#include "absl/status/statusor.h"
#include "core/students/decision_tree.h"

namespace xrl::explain {

inline constexpr int kRulesFormatVersion = 1;

// {"format": "xrl.tree_rules", "version": 1, "env_id", "criterion", "depth", "leaves",
//  "feature_names", "action_names", "tree": NODE}. A split NODE has "nodeid", "depth", "split"
// (feature name), "split_index", "split_condition" (threshold), "yes" (node id taken when
// feature <= threshold), "no", "samples", "weighted_samples", "impurity", "value" (weighted class
// counts) and "children" [yes node, no node]; a leaf has "leaf" (action id) and "action_name"
// instead of the split keys. Node ids are the flat tree's indices.
nlohmann::json TreeRulesJson(const students::DecisionTree& tree);

// Rebuilds the tree from TreeRulesJson's output (round trip).
absl::StatusOr<students::DecisionTree> TreeFromRulesJson(const nlohmann::json& rules);

// scikit-learn's export_text layout ("|--- Pole Angle <= 0.001597"), thresholds with `decimals`
// digits. Leaves print "class: <id>" or, with action_names, "class: <name>".
std::string TreeRulesText(const students::DecisionTree& tree, int decimals = 6,
                          bool action_names = false);

// Graphviz DOT, one box per node (condition, impurity, samples, value, class name), filled with
// the majority action's colour, more opaque the purer the node; edges from the root are labelled
// True / False.
std::string TreeDot(const students::DecisionTree& tree);

}  // namespace xrl::explain

#endif  // XRL_CORE_EXPLAIN_TREE_EXPORT_H_
