// Human-readable forms of a fitted tree of either action kind, with the registry's feature and
// action names: nested rules JSON (xgboost-style dump keys) with a reader back, scikit-learn
// export_text-style text, and Graphviz DOT in the style of export_graphviz. What a leaf shows is
// the kind's: a class (classification) or the action values ("Torque = 1.73", regression).
#ifndef XRL_CORE_EXPLAIN_TREE_EXPORT_H_
#define XRL_CORE_EXPLAIN_TREE_EXPORT_H_

#include <nlohmann/json.hpp>
#include <string>

#include "absl/status/statusor.h"
#include "core/envs/env_spec.h"
#include "core/rl/action_space.h"
#include "core/students/tree.h"

namespace xrl::explain {

inline constexpr int kRulesFormatVersion = 1;
// The rules of a tree with oblique splits (which add keys a version-1 reader would ignore).
inline constexpr int kObliqueRulesFormatVersion = 2;

// The left side of a split's test with feature names: "Pole Angle" for an axis-aligned split,
// "Pole Angle + 0.5 * Pole Angular Velocity" for an oblique one (weights in their shortest exact
// decimal form; a weight of 1 is not printed, -1 prints as "-name" first and " - name" after).
std::string SplitExpression(const envs::EnvSpec& spec, const students::TreeNode& split);

// {"format", "version": 1, "env_id", "depth", "leaves", "feature_names", "action_names",
//  "tree": NODE}; format "xrl.tree_rules" with "criterion" for a classification tree,
// "xrl.regression_tree_rules" for a regression tree. Every NODE has "nodeid" (the flat tree's
// index), "depth", "samples", "weighted_samples", "impurity", "value" (weighted class counts, or
// the mean action per component). A split NODE adds "split" (feature name), "split_index",
// "split_condition" (threshold), "yes" (node id taken when feature <= threshold), "no" and
// "children" [yes node, no node]. An oblique split (version 2) has "split" = its weighted sum
// ("Pole Angle + 0.5 * Pole Angular Velocity"), "split_index" its first feature, and adds
// "split_features" (names), "split_indices" and "split_weights" (feature units); "yes" is taken
// when the sum <= split_condition. A leaf adds "leaf": the action id and "action_name"
// (classification), or the action values, unclipped as fitted, and "rule" ("Torque = 1.73").
template <rl::ActionSpace Space>
nlohmann::json TreeRulesJson(const students::Tree<Space>& tree);

// Rebuilds the tree from TreeRulesJson's output (round trip); a regression tree takes its
// environment's action box. InvalidArgumentError naming the key on malformed rules.
template <rl::ActionSpace Space>
absl::StatusOr<students::Tree<Space>> TreeFromRulesJson(const nlohmann::json& rules);

// scikit-learn's export_text layout ("|--- Pole Angle <= 0.001597"), numbers with `decimals`
// digits; an oblique split prints its weighted sum and its threshold in the shortest decimal form
// that reads back exactly ("|--- Pole Angle + 0.5 * Pole Angular Velocity <= 0.0012").
// Classification leaves print "class: <id>" or, with action_names, "class: <name>"; regression
// leaves "value: [0.793653]" or, with action_names, "Force = 0.793653".
template <rl::ActionSpace Space>
std::string TreeRulesText(const students::Tree<Space>& tree, int decimals = 6,
                          bool action_names = false);

// Graphviz DOT, one box per node (condition, impurity, samples, value, and the class name or the
// leaf's "Torque = 1.73"); edges from the root are labelled True / False. Classification boxes
// are filled with the majority action's colour, more opaque the purer the node; regression boxes
// from white (lowest first-component value of the tree) to orange (highest).
template <rl::ActionSpace Space>
std::string TreeDot(const students::Tree<Space>& tree);

}  // namespace xrl::explain

#endif  // XRL_CORE_EXPLAIN_TREE_EXPORT_H_
