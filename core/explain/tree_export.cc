#include "core/explain/tree_export.h"

#include <algorithm>
#include <functional>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "core/envs/registry.h"

namespace xrl::explain {
namespace {

const envs::EnvSpec& SpecOf(const students::DecisionTree& tree) {
  // A DecisionTree is only built for registered environments.
  return **envs::FindEnv(tree.env_id());
}

std::string Compact(double v) { return absl::StrFormat("%.6g", v); }

}  // namespace

nlohmann::json TreeRulesJson(const students::DecisionTree& tree) {
  const envs::EnvSpec& spec = SpecOf(tree);
  const auto& nodes = tree.nodes();
  std::function<nlohmann::json(int, int)> node_json = [&](int i, int depth) {
    const students::TreeNode& n = nodes[i];
    nlohmann::json j = {{"nodeid", i}, {"depth", depth}};
    if (n.is_leaf()) {
      j["leaf"] = n.action;
      j["action_name"] = spec.action_names[n.action];
    } else {
      j["split"] = spec.observation_names[n.feature];
      j["split_index"] = n.feature;
      j["split_condition"] = n.threshold;
      j["yes"] = n.left;
      j["no"] = n.right;
    }
    j["samples"] = n.samples;
    j["weighted_samples"] = n.weighted_samples;
    j["impurity"] = n.impurity;
    j["value"] = n.value;
    if (!n.is_leaf()) j["children"] = {node_json(n.left, depth + 1), node_json(n.right, depth + 1)};
    return j;
  };
  return {{"format", "xrl.tree_rules"},
          {"version", kRulesFormatVersion},
          {"env_id", tree.env_id()},
          {"criterion", tree.criterion()},
          {"depth", tree.depth()},
          {"leaves", tree.num_leaves()},
          {"feature_names", spec.observation_names},
          {"action_names", spec.action_names},
          {"tree", node_json(0, 0)}};
}

absl::StatusOr<students::DecisionTree> TreeFromRulesJson(const nlohmann::json& rules) {
  if (!rules.is_object() || rules.value("format", "") != "xrl.tree_rules") {
    return absl::InvalidArgumentError("not xrl tree rules (format != xrl.tree_rules)");
  }
  if (rules.value("version", -1) != kRulesFormatVersion) {
    return absl::InvalidArgumentError(
        absl::StrCat("unsupported tree rules version ", rules.value("version", -1)));
  }
  try {
    const std::string env_id = rules.at("env_id").get<std::string>();
    absl::StatusOr<const envs::EnvSpec*> spec = envs::FindEnv(env_id);
    if (!spec.ok()) return spec.status();
    std::vector<const nlohmann::json*> by_id;
    std::function<absl::Status(const nlohmann::json&)> collect = [&](const nlohmann::json& n) {
      const int id = n.at("nodeid").get<int>();
      if (id < 0 || id > 1000000) return absl::InvalidArgumentError("bad nodeid");
      if (static_cast<int>(by_id.size()) <= id) by_id.resize(id + 1, nullptr);
      if (by_id[id] != nullptr) return absl::InvalidArgumentError("duplicate nodeid");
      by_id[id] = &n;
      if (n.contains("children")) {
        for (const auto& c : n.at("children")) {
          if (absl::Status s = collect(c); !s.ok()) return s;
        }
      }
      return absl::OkStatus();
    };
    if (absl::Status s = collect(rules.at("tree")); !s.ok()) return s;
    nlohmann::json flat_nodes = {
        {"feature", nlohmann::json::array()},  {"threshold", nlohmann::json::array()},
        {"left", nlohmann::json::array()},     {"right", nlohmann::json::array()},
        {"samples", nlohmann::json::array()},  {"weighted_samples", nlohmann::json::array()},
        {"impurity", nlohmann::json::array()}, {"value", nlohmann::json::array()}};
    for (size_t i = 0; i < by_id.size(); ++i) {
      if (by_id[i] == nullptr) return absl::InvalidArgumentError("node ids are not contiguous");
      const nlohmann::json& n = *by_id[i];
      const bool leaf = n.contains("leaf");
      flat_nodes["feature"].push_back(leaf ? -1 : n.at("split_index").get<int>());
      flat_nodes["threshold"].push_back(leaf ? 0.0 : n.at("split_condition").get<double>());
      flat_nodes["left"].push_back(leaf ? -1 : n.at("yes").get<int>());
      flat_nodes["right"].push_back(leaf ? -1 : n.at("no").get<int>());
      flat_nodes["samples"].push_back(n.at("samples"));
      flat_nodes["weighted_samples"].push_back(n.at("weighted_samples"));
      flat_nodes["impurity"].push_back(n.at("impurity"));
      flat_nodes["value"].push_back(n.at("value"));
    }
    return students::DecisionTree::FromJson({{"format", "xrl.decision_tree"},
                                             {"version", students::DecisionTree::kFormatVersion},
                                             {"env_id", env_id},
                                             {"obs_dim", (*spec)->obs_dim()},
                                             {"num_actions", (*spec)->num_actions()},
                                             {"criterion", rules.value("criterion", "gini")},
                                             {"nodes", flat_nodes}});
  } catch (const nlohmann::json::exception& e) {
    return absl::InvalidArgumentError(absl::StrCat("tree rules: ", e.what()));
  }
}

std::string TreeRulesText(const students::DecisionTree& tree, int decimals, bool action_names) {
  const envs::EnvSpec& spec = SpecOf(tree);
  const auto& nodes = tree.nodes();
  std::string out;
  std::function<void(int, int)> emit = [&](int i, int depth) {
    std::string indent;
    for (int k = 0; k < depth; ++k) indent += "|   ";
    const students::TreeNode& n = nodes[i];
    if (n.is_leaf()) {
      absl::StrAppend(&out, indent, "|--- class: ",
                      action_names ? spec.action_names[n.action] : absl::StrCat(n.action), "\n");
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

std::string TreeDot(const students::DecisionTree& tree) {
  const envs::EnvSpec& spec = SpecOf(tree);
  // One base colour per action (RGB), blended towards white by impurity as export_graphviz does.
  static constexpr int kPalette[][3] = {
      {229, 129, 57}, {57, 157, 229}, {100, 200, 100}, {200, 80, 200}, {220, 200, 60}};
  std::string out =
      "digraph Tree {\n"
      "node [shape=box, style=\"filled, rounded\", color=\"black\", fontname=\"helvetica\"] ;\n"
      "edge [fontname=\"helvetica\"] ;\n";
  const auto& nodes = tree.nodes();
  for (size_t i = 0; i < nodes.size(); ++i) {
    const students::TreeNode& n = nodes[i];
    std::vector<double> sorted = n.value;
    std::sort(sorted.rbegin(), sorted.rend());
    const double total = n.weighted_samples > 0 ? n.weighted_samples : 1.0;
    const double first = sorted[0] / total;
    const double second = sorted.size() > 1 ? sorted[1] / total : 0.0;
    const double alpha = second >= 1.0 ? 0.0 : (first - second) / (1.0 - second);
    const int* rgb = kPalette[n.action % 5];
    const std::string fill =
        absl::StrFormat("#%02x%02x%02x", static_cast<int>(255 - alpha * (255 - rgb[0]) + 0.5),
                        static_cast<int>(255 - alpha * (255 - rgb[1]) + 0.5),
                        static_cast<int>(255 - alpha * (255 - rgb[2]) + 0.5));
    std::vector<std::string> value_cells;
    for (double v : n.value) value_cells.push_back(Compact(v));
    std::string label;
    if (!n.is_leaf()) {
      label = absl::StrCat(spec.observation_names[n.feature], " <= ", Compact(n.threshold), "\\n");
    }
    absl::StrAppend(&label, tree.criterion(), " = ", absl::StrFormat("%.3f", n.impurity),
                    "\\nsamples = ", n.samples, "\\nvalue = [", absl::StrJoin(value_cells, ", "),
                    "]\\nclass = ", spec.action_names[n.action]);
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
