// Human-readable forms of a regression tree (continuous actions), with the registry's feature and
// action names: scikit-learn export_text-style text and nested rules JSON whose leaves carry the
// action value ("Torque = 1.73").
#ifndef XRL_CORE_EXPLAIN_REGRESSION_TREE_EXPORT_H_
#define XRL_CORE_EXPLAIN_REGRESSION_TREE_EXPORT_H_

#include <nlohmann/json.hpp>
#include <string>

#include "core/students/regression_tree.h"

namespace xrl::explain {

// scikit-learn's export_text layout for DecisionTreeRegressor: "|--- Velocity <= 0.006029" and
// leaves "|--- value: [0.793653]", every number with `decimals` digits. With action_names the
// leaves read "|--- Force = 0.793653" instead.
std::string RegressionTreeRulesText(const students::RegressionTree& tree, int decimals = 6,
                                    bool action_names = false);

// {"format": "xrl.regression_tree_rules", "version": 1, "env_id", "depth", "leaves",
//  "feature_names", "action_names", "tree": NODE}. A split NODE has "nodeid", "depth", "split"
// (feature name), "split_index", "split_condition" (threshold), "yes" (node taken when
// feature <= threshold), "no", "samples", "weighted_samples", "impurity" (mean squared error),
// "value" (mean action per component) and "children" [yes, no]; a leaf has "leaf" (the action
// values, unclipped as fitted) and "rule" ("Torque = 1.73") instead of the split keys.
nlohmann::json RegressionTreeRulesJson(const students::RegressionTree& tree);

// Graphviz DOT in export_graphviz's regression style: one box per node (condition,
// squared_error, samples, value, and the leaf's "Torque = 1.73"), filled from white (lowest
// first-component value of the tree) to orange (highest); edges from the root labelled True /
// False.
std::string RegressionTreeDot(const students::RegressionTree& tree);

}  // namespace xrl::explain

#endif  // XRL_CORE_EXPLAIN_REGRESSION_TREE_EXPORT_H_
