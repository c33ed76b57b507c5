#include "core/students/decision_tree.h"

#include <algorithm>
#include <functional>

#include "absl/strings/str_cat.h"
#include "core/envs/registry.h"
#include "core/students/impurity.h"
#include "core/students/tree_nodes.h"
#include "core/util/json_reader.h"

namespace xrl::students {

DecisionTree::DecisionTree(std::string env_id, int obs_dim, int num_actions,
                           std::vector<TreeNode> nodes, std::string criterion)
    : env_id_(std::move(env_id)),
      obs_dim_(obs_dim),
      num_actions_(num_actions),
      nodes_(std::move(nodes)),
      criterion_(std::move(criterion)) {}

int DecisionTree::Leaf(std::span<const float> obs) const { return LeafOf(nodes_, obs); }

std::vector<int> DecisionTree::Path(std::span<const float> obs) const {
  return PathOf(nodes_, obs);
}

void DecisionTree::ActionProbabilities(std::span<const float> obs, std::span<double> probs) const {
  const TreeNode& leaf = nodes_[Leaf(obs)];
  for (int a = 0; a < num_actions_; ++a) {
    probs[a] = leaf.weighted_samples > 0 ? leaf.value[a] / leaf.weighted_samples : 0.0;
  }
}

int DecisionTree::depth() const { return TreeDepth(nodes_); }

int DecisionTree::num_leaves() const { return CountLeaves(nodes_); }

std::vector<double> DecisionTree::FeatureImportances() const {
  return TreeFeatureImportances(nodes_, obs_dim_);
}

DecisionTree DecisionTree::MergeSameActionLeaves() const {
  // The single action a subtree predicts everywhere, or -1.
  std::vector<int> uniform(nodes_.size(), -1);
  for (int i = static_cast<int>(nodes_.size()) - 1; i >= 0; --i) {
    const TreeNode& n = nodes_[i];
    if (n.is_leaf()) {
      uniform[i] = n.action;
    } else if (uniform[n.left] >= 0 && uniform[n.left] == uniform[n.right]) {
      uniform[i] = uniform[n.left];
    }
  }
  std::vector<TreeNode> out;
  std::function<int(int)> copy = [&](int i) {
    const int index = static_cast<int>(out.size());
    out.push_back(nodes_[i]);
    if (nodes_[i].is_leaf()) return index;
    if (uniform[i] >= 0) {
      TreeNode& leaf = out[index];
      leaf.feature = -1;
      leaf.threshold = 0.0;
      leaf.left = leaf.right = -1;
      leaf.action = uniform[i];
      return index;
    }
    const int left = copy(nodes_[i].left);
    const int right = copy(nodes_[i].right);
    out[index].left = left;
    out[index].right = right;
    return index;
  };
  copy(0);
  return DecisionTree(env_id_, obs_dim_, num_actions_, std::move(out), criterion_);
}

bool DecisionTree::Equal(const DecisionTree& other) const {
  return env_id_ == other.env_id_ && obs_dim_ == other.obs_dim_ &&
         num_actions_ == other.num_actions_ && criterion_ == other.criterion_ &&
         nodes_ == other.nodes_;
}

nlohmann::json DecisionTree::ToJson() const {
  nlohmann::json nodes = {
      {"feature", nlohmann::json::array()},  {"threshold", nlohmann::json::array()},
      {"left", nlohmann::json::array()},     {"right", nlohmann::json::array()},
      {"samples", nlohmann::json::array()},  {"weighted_samples", nlohmann::json::array()},
      {"impurity", nlohmann::json::array()}, {"value", nlohmann::json::array()}};
  for (const TreeNode& n : nodes_) {
    nodes["feature"].push_back(n.feature);
    nodes["threshold"].push_back(n.threshold);
    nodes["left"].push_back(n.left);
    nodes["right"].push_back(n.right);
    nodes["samples"].push_back(n.samples);
    nodes["weighted_samples"].push_back(n.weighted_samples);
    nodes["impurity"].push_back(n.impurity);
    nodes["value"].push_back(n.value);
  }
  return {{"format", "xrl.decision_tree"},
          {"version", kFormatVersion},
          {"env_id", env_id_},
          {"obs_dim", obs_dim_},
          {"num_actions", num_actions_},
          {"criterion", criterion_},
          {"nodes", nodes}};
}

absl::StatusOr<DecisionTree> DecisionTree::FromJson(const nlohmann::json& j) {
  util::JsonReader r(j);
  r.ReadHeader("xrl.decision_tree", kFormatVersion, "decision tree");
  std::string env_id, criterion;
  int obs_dim = 0, num_actions = 0;
  r.Read("env_id", &env_id);
  r.Read("obs_dim", &obs_dim);
  r.Read("num_actions", &num_actions);
  r.Read("criterion", &criterion);
  r.Merge("", ParseCriterion(criterion).status());  // its message names the key
  std::vector<int> feature, left, right, samples;
  std::vector<double> threshold, weighted, impurity;
  std::vector<std::vector<double>> value;
  util::JsonReader n = r.Object("nodes");
  n.Read("feature", &feature);
  n.Read("threshold", &threshold);
  n.Read("left", &left);
  n.Read("right", &right);
  n.Read("samples", &samples);
  n.Read("weighted_samples", &weighted);
  n.Read("impurity", &impurity);
  n.Read("value", &value);
  if (!r.ok()) return r.status();

  absl::StatusOr<const envs::EnvSpec*> spec = envs::FindEnv(env_id);
  if (!spec.ok()) return spec.status();
  if (obs_dim != (*spec)->obs_dim() || num_actions != (*spec)->num_actions()) {
    return absl::InvalidArgumentError("decision tree dimensions do not match its environment");
  }
  const size_t count = feature.size();
  if (count == 0 || threshold.size() != count || left.size() != count || right.size() != count ||
      samples.size() != count || weighted.size() != count || impurity.size() != count ||
      value.size() != count) {
    return absl::InvalidArgumentError("decision tree node arrays differ in length or are empty");
  }
  std::vector<TreeNode> nodes(count);
  for (size_t i = 0; i < count; ++i) {
    TreeNode& t = nodes[i];
    t.feature = feature[i];
    t.threshold = threshold[i];
    t.left = left[i];
    t.right = right[i];
    t.samples = samples[i];
    t.weighted_samples = weighted[i];
    t.impurity = impurity[i];
    t.value = std::move(value[i]);
    // Children after their parent: the class invariant, and it rules out cycles.
    const int self = static_cast<int>(i);
    const bool leaf_ok = t.feature == -1 && t.left == -1 && t.right == -1;
    const bool split_ok = t.feature >= 0 && t.feature < obs_dim && t.left > self &&
                          t.right > self && t.left < static_cast<int>(count) &&
                          t.right < static_cast<int>(count);
    if ((!leaf_ok && !split_ok) || static_cast<int>(t.value.size()) != num_actions) {
      return absl::InvalidArgumentError(absl::StrCat("decision tree node ", i, " is malformed"));
    }
    t.action = static_cast<int>(std::max_element(t.value.begin(), t.value.end()) - t.value.begin());
  }
  return DecisionTree(env_id, obs_dim, num_actions, std::move(nodes), std::move(criterion));
}

}  // namespace xrl::students
