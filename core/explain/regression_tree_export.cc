#include "core/explain/regression_tree_export.h"

#include <algorithm>
#include <functional>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "core/envs/registry.h"

namespace xrl::explain {
namespace {

const envs::EnvSpec& SpecOf(const students::RegressionTree& tree) {
  // A RegressionTree is only built for registered environments.
  return **envs::FindEnv(tree.env_id());
}

// "Torque = 1.73" (one component) or "Force_x = .., Force_y = .." joined by ", ".
std::string LeafRule(const envs::EnvSpec& spec, const std::vector<double>& value, int decimals) {
  std::vector<std::string> parts;
  for (size_t k = 0; k < value.size(); ++k) {
    parts.push_back(absl::StrFormat("%s = %.*f", spec.action_names[k], decimals, value[k]));
  }
  return absl::StrJoin(parts, ", ");
}

}  // namespace

std::string RegressionTreeRulesText(const students::RegressionTree& tree, int decimals,
                                    bool action_names) {
  const envs::EnvSpec& spec = SpecOf(tree);
  const auto& nodes = tree.nodes();
  std::string out;
  std::function<void(int, int)> emit = [&](int i, int depth) {
    std::string indent;
    for (int k = 0; k < depth; ++k) indent += "|   ";
    const students::TreeNode& n = nodes[i];
    if (n.is_leaf()) {
      if (action_names) {
        absl::StrAppend(&out, indent, "|--- ", LeafRule(spec, n.value, decimals), "\n");
        return;
      }
      std::vector<std::string> values;
      for (double v : n.value) values.push_back(absl::StrFormat("%.*f", decimals, v));
      absl::StrAppend(&out, indent, "|--- value: [", absl::StrJoin(values, ", "), "]\n");
      return;
    }
    const std::string& name = spec.observation_names[n.feature];
    const std::string threshold = absl::StrFormat("%.*f", decimals, n.threshold);
    absl::StrAppend(&out, indent, "|--- ", name, " <= ", threshold, "\n");
    emit(n.left, depth + 1);
    absl::StrAppend(&out, indent, "|--- ", name, " >  ", threshold, "\n");
    emit(n.right, depth + 1);
  };
  emit(0, 0);
  return out;
}

nlohmann::json RegressionTreeRulesJson(const students::RegressionTree& tree) {
  const envs::EnvSpec& spec = SpecOf(tree);
  const auto& nodes = tree.nodes();
  std::function<nlohmann::json(int, int)> node = [&](int i, int depth) {
    const students::TreeNode& n = nodes[i];
    nlohmann::json j = {{"nodeid", i},
                        {"depth", depth},
                        {"samples", n.samples},
                        {"weighted_samples", n.weighted_samples},
                        {"impurity", n.impurity},
                        {"value", n.value}};
    if (n.is_leaf()) {
      j["leaf"] = n.value;
      j["rule"] = LeafRule(spec, n.value, 6);
      return j;
    }
    j["split"] = spec.observation_names[n.feature];
    j["split_index"] = n.feature;
    j["split_condition"] = n.threshold;
    j["yes"] = n.left;
    j["no"] = n.right;
    j["children"] = {node(n.left, depth + 1), node(n.right, depth + 1)};
    return j;
  };
  return {{"format", "xrl.regression_tree_rules"},
          {"version", 1},
          {"env_id", tree.env_id()},
          {"depth", tree.depth()},
          {"leaves", tree.num_leaves()},
          {"feature_names", spec.observation_names},
          {"action_names", spec.action_names},
          {"tree", node(0, 0)}};
}

std::string RegressionTreeDot(const students::RegressionTree& tree) {
  const envs::EnvSpec& spec = SpecOf(tree);
  const auto& nodes = tree.nodes();
  double lo = nodes[0].value[0], hi = nodes[0].value[0];
  for (const students::TreeNode& n : nodes) {
    lo = std::min(lo, n.value[0]);
    hi = std::max(hi, n.value[0]);
  }
  std::string out =
      "digraph Tree {\n"
      "node [shape=box, style=\"filled, rounded\", color=\"black\", fontname=\"helvetica\"] ;\n"
      "edge [fontname=\"helvetica\"] ;\n";
  for (size_t i = 0; i < nodes.size(); ++i) {
    const students::TreeNode& n = nodes[i];
    // export_graphviz's regression colouring: alpha from the value's place in [lo, hi].
    const double alpha = hi > lo ? (n.value[0] - lo) / (hi - lo) : 0.0;
    const std::string fill =
        absl::StrFormat("#%02x%02x%02x", static_cast<int>(255 - alpha * (255 - 229) + 0.5),
                        static_cast<int>(255 - alpha * (255 - 129) + 0.5),
                        static_cast<int>(255 - alpha * (255 - 57) + 0.5));
    std::vector<std::string> values;
    for (double v : n.value) values.push_back(absl::StrFormat("%.3f", v));
    std::string label;
    if (!n.is_leaf()) {
      label = absl::StrCat(spec.observation_names[n.feature],
                           " <= ", absl::StrFormat("%.6g", n.threshold), "\\n");
    }
    absl::StrAppend(&label, "squared_error = ", absl::StrFormat("%.3f", n.impurity),
                    "\\nsamples = ", n.samples, "\\nvalue = [", absl::StrJoin(values, ", "), "]");
    if (n.is_leaf()) absl::StrAppend(&label, "\\n", LeafRule(spec, n.value, 3));
    absl::StrAppend(&out, i, " [label=\"", label, "\", fillcolor=\"", fill, "\"] ;\n");
  }
  for (size_t i = 0; i < nodes.size(); ++i) {
    const students::TreeNode& n = nodes[i];
    if (n.is_leaf()) continue;
    if (i == 0) {
      absl::StrAppend(&out, "0 -> ", n.left,
                      " [labeldistance=2.5, labelangle=45, headlabel=\"True\"] ;\n");
      absl::StrAppend(&out, "0 -> ", n.right,
                      " [labeldistance=2.5, labelangle=-45, headlabel=\"False\"] ;\n");
    } else {
      absl::StrAppend(&out, i, " -> ", n.left, " ;\n", i, " -> ", n.right, " ;\n");
    }
  }
  out += "}\n";
  return out;
}

}  // namespace xrl::explain
