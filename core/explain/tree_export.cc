#include "core/explain/tree_export.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <map>
#include <optional>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "core/envs/registry.h"
#include "core/util/json_reader.h"

namespace xrl::explain {
namespace {

template <typename Space>
constexpr bool kRegression = Space::kContinuous;
template <typename Space>
constexpr const char* kRulesFormat =
    Space::kContinuous ? "xrl.regression_tree_rules" : "xrl.tree_rules";

template <typename Space>
const envs::EnvSpec& SpecOf(const students::Tree<Space>& tree) {
  // A tree is only built for registered environments.
  return **envs::FindEnv(tree.env_id());
}

std::string Compact(double v) { return absl::StrFormat("%.6g", v); }

// A regression leaf for people: "Torque = 1.73" (one component) or "Force_x = .., Force_y = .."
// joined by ", ".
std::string LeafRule(const envs::EnvSpec& spec, const std::vector<double>& value, int decimals) {
  std::vector<std::string> parts;
  for (size_t k = 0; k < value.size(); ++k) {
    parts.push_back(absl::StrFormat("%s = %.*f", spec.action_names[k], decimals, value[k]));
  }
  return absl::StrJoin(parts, ", ");
}

// The shortest decimal form that reads back as `v` ("0.5", "-0.0123").
std::string Shortest(double v) {
  for (int digits = 1; digits < 17; ++digits) {
    const std::string text = absl::StrFormat("%.*g", digits, v);
    if (std::strtod(text.c_str(), nullptr) == v) return text;
  }
  return absl::StrFormat("%.17g", v);
}

}  // namespace

std::string SplitExpression(const envs::EnvSpec& spec, const students::TreeNode& n) {
  if (!n.is_oblique()) return spec.observation_names[n.feature];
  std::string out;
  for (size_t i = 0; i < n.split_weights.size(); ++i) {
    const double w = n.split_weights[i];
    const std::string& name = spec.observation_names[n.split_features[i]];
    const double magnitude = std::abs(w);
    if (i == 0) {
      if (w < 0) out += "-";
    } else {
      out += w < 0 ? " - " : " + ";
    }
    if (magnitude != 1.0) absl::StrAppend(&out, Shortest(magnitude), " * ");
    out += name;
  }
  return out;
}

namespace {

std::string SplitText(const envs::EnvSpec& spec, const students::TreeNode& n) {
  return SplitExpression(spec, n);
}

// Rules nodes nest one level per tree level; deeper input is refused before the recursion that
// reads it could exhaust the stack.
constexpr int kMaxRulesNesting = 1000;

// "#rrggbb" of `rgb` blended towards white by 1 - alpha, as export_graphviz does.
std::string Fill(const int rgb[3], double alpha) {
  return absl::StrFormat("#%02x%02x%02x", static_cast<int>(255 - alpha * (255 - rgb[0]) + 0.5),
                         static_cast<int>(255 - alpha * (255 - rgb[1]) + 0.5),
                         static_cast<int>(255 - alpha * (255 - rgb[2]) + 0.5));
}

}  // namespace

template <rl::ActionSpace Space>
nlohmann::json TreeRulesJson(const students::Tree<Space>& tree) {
  const envs::EnvSpec& spec = SpecOf(tree);
  const auto& nodes = tree.nodes();
  std::function<nlohmann::json(int, int)> node_json = [&](int i, int depth) {
    const students::TreeNode& n = nodes[i];
    nlohmann::json j = {{"nodeid", i},
                        {"depth", depth},
                        {"samples", n.samples},
                        {"weighted_samples", n.weighted_samples},
                        {"impurity", n.impurity},
                        {"value", n.value}};
    if (n.is_leaf()) {
      if constexpr (kRegression<Space>) {
        j["leaf"] = n.value;
        j["rule"] = LeafRule(spec, n.value, 6);
      } else {
        j["leaf"] = n.action;
        j["action_name"] = spec.action_names[n.action];
      }
      return j;
    }
    j["split"] = SplitText(spec, n);
    j["split_index"] = n.feature;
    j["split_condition"] = n.threshold;
    if (n.is_oblique()) {
      std::vector<std::string> names;
      for (int f : n.split_features) names.push_back(spec.observation_names[f]);
      j["split_features"] = names;
      j["split_indices"] = n.split_features;
      j["split_weights"] = n.split_weights;
    }
    j["yes"] = n.left;
    j["no"] = n.right;
    j["children"] = {node_json(n.left, depth + 1), node_json(n.right, depth + 1)};
    return j;
  };
  const int version = tree.has_oblique_splits() ? kObliqueRulesFormatVersion : kRulesFormatVersion;
  nlohmann::json rules = {
      {"format", kRulesFormat<Space>},     {"version", version},
      {"env_id", tree.env_id()},           {"depth", tree.depth()},
      {"leaves", tree.num_leaves()},       {"feature_names", spec.observation_names},
      {"action_names", spec.action_names}, {"tree", node_json(0, 0)}};
  if constexpr (!kRegression<Space>) rules["criterion"] = tree.criterion();
  return rules;
}

template <rl::ActionSpace Space>
absl::StatusOr<students::Tree<Space>> TreeFromRulesJson(const nlohmann::json& rules) {
  util::JsonReader r(rules);
  const bool oblique = rules.is_object() && rules.contains("version") &&
                       rules["version"].is_number_integer() &&
                       rules["version"].get<int64_t>() == kObliqueRulesFormatVersion;
  r.ReadHeader(kRulesFormat<Space>, oblique ? kObliqueRulesFormatVersion : kRulesFormatVersion,
               kRegression<Space> ? "regression tree rules" : "tree rules");
  std::string env_id, criterion;
  r.Read("env_id", &env_id);
  if constexpr (!kRegression<Space>) r.Read("criterion", &criterion);
  if (!r.ok()) return r.status();
  absl::StatusOr<const envs::EnvSpec*> spec = envs::FindEnv(env_id);
  if (!spec.ok()) return spec.status();

  // The nested nodes by id, read depth first; Tree::FromJson checks the structure.
  std::map<int, students::TreeNode> by_id;
  std::function<void(util::JsonReader&, int)> collect = [&](util::JsonReader& n, int level) {
    if (level > kMaxRulesNesting) {
      n.Fail("", absl::StrCat("nodes nest deeper than ", kMaxRulesNesting, " levels"));
      return;
    }
    int id = 0;
    students::TreeNode f;
    n.Read("nodeid", &id);
    const bool leaf = n.Find("leaf") != nullptr;
    if (!leaf) {
      n.Read("split_index", &f.feature);
      n.Read("split_condition", &f.threshold);
      n.Read("yes", &f.left);
      n.Read("no", &f.right);
      // Oblique splits (version 2): indices read as numbers; Tree::FromJson checks them.
      if (oblique && n.Find("split_weights") != nullptr) {
        std::vector<double> indices;
        n.Read("split_indices", &indices);
        n.Read("split_weights", &f.split_weights);
        for (double v : indices) f.split_features.push_back(static_cast<int>(v));
        if (n.ok() &&
            (indices.size() < 2 || std::any_of(indices.begin(), indices.end(), [](double v) {
               return !(v >= 0.0 && v < 1e9 && v == std::floor(v));
             }))) {
          n.Fail("split_indices", "must be at least two feature indices");
        }
      }
    }
    n.Read("samples", &f.samples);
    n.Read("weighted_samples", &f.weighted_samples);
    n.Read("impurity", &f.impurity);
    n.Read("value", &f.value);
    if (n.ok() && !by_id.emplace(id, std::move(f)).second) {
      n.Fail("nodeid", absl::StrCat("duplicate id ", id));
    }
    if (leaf || !n.ok()) return;
    for (util::JsonReader& child : n.Objects("children")) collect(child, level + 1);
  };
  util::JsonReader root = r.Object("tree");
  if (r.ok()) collect(root, 0);
  if (!r.ok()) return r.status();
  // Ids 0..size-1: the map is ordered and its keys distinct.
  if (by_id.begin()->first != 0 || by_id.rbegin()->first != static_cast<int>(by_id.size()) - 1) {
    return absl::InvalidArgumentError("tree rules: node ids are not 0..(number of nodes - 1)");
  }
  std::vector<students::TreeNode> nodes;
  for (auto& [id, f] : by_id) nodes.push_back(std::move(f));
  // The tree as read, unchecked; its flat form goes through Tree::FromJson, which checks the
  // structure as for a saved tree.
  std::optional<students::Tree<Space>> read;
  if constexpr (kRegression<Space>) {
    read.emplace(env_id, (*spec)->obs_dim(), (*spec)->action_box.low, (*spec)->action_box.high,
                 std::move(nodes));
  } else {
    read.emplace(env_id, (*spec)->obs_dim(), (*spec)->num_actions(), std::move(nodes), criterion);
  }
  return students::Tree<Space>::FromJson(read->ToJson());
}

template <rl::ActionSpace Space>
std::string TreeRulesText(const students::Tree<Space>& tree, int decimals, bool action_names) {
  const envs::EnvSpec& spec = SpecOf(tree);
  const auto& nodes = tree.nodes();
  std::string out;
  std::function<void(int, int)> emit = [&](int i, int depth) {
    std::string indent;
    for (int k = 0; k < depth; ++k) indent += "|   ";
    const students::TreeNode& n = nodes[i];
    if (n.is_leaf()) {
      std::string leaf;
      if constexpr (kRegression<Space>) {
        if (action_names) {
          leaf = LeafRule(spec, n.value, decimals);
        } else {
          std::vector<std::string> values;
          for (double v : n.value) values.push_back(absl::StrFormat("%.*f", decimals, v));
          leaf = absl::StrCat("value: [", absl::StrJoin(values, ", "), "]");
        }
      } else {
        leaf = absl::StrCat("class: ",
                            action_names ? spec.action_names[n.action] : absl::StrCat(n.action));
      }
      absl::StrAppend(&out, indent, "|--- ", leaf, "\n");
      return;
    }
    const std::string name = SplitText(spec, n);
    // An oblique threshold was rounded to the digits its rule needs: printed exactly.
    const std::string threshold =
        n.is_oblique() ? Shortest(n.threshold) : absl::StrFormat("%.*f", decimals, n.threshold);
    absl::StrAppend(&out, indent, "|--- ", name, " <= ", threshold, "\n");
    emit(n.left, depth + 1);
    absl::StrAppend(&out, indent, "|--- ", name, " >  ", threshold, "\n");
    emit(n.right, depth + 1);
  };
  emit(0, 0);
  return out;
}

template <rl::ActionSpace Space>
std::string TreeDot(const students::Tree<Space>& tree) {
  const envs::EnvSpec& spec = SpecOf(tree);
  const auto& nodes = tree.nodes();
  // Regression colouring: alpha from the node's first value's place in the tree's [lo, hi].
  double lo = nodes[0].value[0], hi = nodes[0].value[0];
  for (const students::TreeNode& n : nodes) {
    lo = std::min(lo, n.value[0]);
    hi = std::max(hi, n.value[0]);
  }
  // Classification: one base colour per action (RGB).
  static constexpr int kPalette[][3] = {
      {229, 129, 57}, {57, 157, 229}, {100, 200, 100}, {200, 80, 200}, {220, 200, 60}};
  std::string out =
      "digraph Tree {\n"
      "node [shape=box, style=\"filled, rounded\", color=\"black\", fontname=\"helvetica\"] ;\n"
      "edge [fontname=\"helvetica\"] ;\n";
  for (size_t i = 0; i < nodes.size(); ++i) {
    const students::TreeNode& n = nodes[i];
    std::string fill, tail;
    std::vector<std::string> value_cells;
    if constexpr (kRegression<Space>) {
      fill = Fill(kPalette[0], hi > lo ? (n.value[0] - lo) / (hi - lo) : 0.0);
      for (double v : n.value) value_cells.push_back(absl::StrFormat("%.3f", v));
      if (n.is_leaf()) tail = absl::StrCat("\\n", LeafRule(spec, n.value, 3));
    } else {
      std::vector<double> sorted = n.value;
      std::sort(sorted.rbegin(), sorted.rend());
      const double total = n.weighted_samples > 0 ? n.weighted_samples : 1.0;
      const double first = sorted[0] / total;
      const double second = sorted.size() > 1 ? sorted[1] / total : 0.0;
      fill = Fill(kPalette[n.action % 5], second >= 1.0 ? 0.0 : (first - second) / (1.0 - second));
      for (double v : n.value) value_cells.push_back(Compact(v));
      tail = absl::StrCat("\\nclass = ", spec.action_names[n.action]);
    }
    std::string label;
    if (!n.is_leaf()) {
      label = absl::StrCat(SplitText(spec, n),
                           " <= ", n.is_oblique() ? Shortest(n.threshold) : Compact(n.threshold),
                           "\\n");
    }
    absl::StrAppend(&label, tree.criterion(), " = ", absl::StrFormat("%.3f", n.impurity),
                    "\\nsamples = ", n.samples, "\\nvalue = [", absl::StrJoin(value_cells, ", "),
                    "]", tail);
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

template nlohmann::json TreeRulesJson(const students::Tree<rl::Discrete>&);
template nlohmann::json TreeRulesJson(const students::Tree<rl::Box>&);
template absl::StatusOr<students::Tree<rl::Discrete>> TreeFromRulesJson<rl::Discrete>(
    const nlohmann::json&);
template absl::StatusOr<students::Tree<rl::Box>> TreeFromRulesJson<rl::Box>(const nlohmann::json&);
template std::string TreeRulesText(const students::Tree<rl::Discrete>&, int, bool);
template std::string TreeRulesText(const students::Tree<rl::Box>&, int, bool);
template std::string TreeDot(const students::Tree<rl::Discrete>&);
template std::string TreeDot(const students::Tree<rl::Box>&);

}  // namespace xrl::explain
