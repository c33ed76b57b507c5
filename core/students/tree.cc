#include "core/students/tree.h"

#include <algorithm>
#include <cmath>
#include <functional>

#include "absl/strings/str_cat.h"
#include "core/envs/registry.h"
#include "core/students/impurity.h"
#include "core/util/json_reader.h"

namespace xrl::students {
namespace {

// The kind's saved-format name and its name in messages.
template <typename Space>
constexpr const char* kFormat = Space::kContinuous ? "xrl.regression_tree" : "xrl.decision_tree";
template <typename Space>
constexpr const char* kWhat = Space::kContinuous ? "regression tree" : "decision tree";

// An oblique split's arrays (tree_node.h): none on a leaf or an axis-aligned split; otherwise at
// least two distinct ascending features in range, the first being `feature`, with finite weights.
bool ObliqueSplitOk(const TreeNode& t, int obs_dim) {
  if (t.split_features.size() != t.split_weights.size()) return false;
  if (t.split_features.empty()) return true;
  if (t.is_leaf() || t.split_features.size() < 2 || t.split_features[0] != t.feature) return false;
  for (size_t i = 0; i < t.split_features.size(); ++i) {
    const int f = t.split_features[i];
    if (f < 0 || f >= obs_dim || (i > 0 && f <= t.split_features[i - 1]) ||
        !std::isfinite(t.split_weights[i])) {
      return false;
    }
  }
  return true;
}

}  // namespace

namespace internal {

const Tree<rl::Discrete>& TreePolicy<rl::Discrete>::self() const {
  return static_cast<const Tree<rl::Discrete>&>(*this);
}

int TreePolicy<rl::Discrete>::num_actions() const { return self().num_outputs(); }

int TreePolicy<rl::Discrete>::Act(std::span<const float> obs) const {
  return self().nodes()[self().Leaf(obs)].action;
}

void TreePolicy<rl::Discrete>::ActionProbabilities(std::span<const float> obs,
                                                   std::span<double> probs) const {
  const TreeNode& leaf = self().nodes()[self().Leaf(obs)];
  for (int a = 0; a < num_actions(); ++a) {
    probs[a] = leaf.weighted_samples > 0 ? leaf.value[a] / leaf.weighted_samples : 0.0;
  }
}

const Tree<rl::Box>& TreePolicy<rl::Box>::self() const {
  return static_cast<const Tree<rl::Box>&>(*this);
}

int TreePolicy<rl::Box>::action_dim() const { return self().num_outputs(); }

void TreePolicy<rl::Box>::Act(std::span<const float> obs, std::span<float> action) const {
  const std::vector<double>& value = self().nodes()[self().Leaf(obs)].value;
  for (int k = 0; k < action_dim(); ++k) {
    action[k] =
        std::clamp(static_cast<float>(value[k]), self().action_low()[k], self().action_high()[k]);
  }
}

}  // namespace internal

template <rl::ActionSpace Space>
Tree<Space>::Tree(std::string env_id, int obs_dim, int num_actions, std::vector<TreeNode> nodes,
                  std::string criterion) requires(!Space::kContinuous)
    : env_id_(std::move(env_id)),
      obs_dim_(obs_dim),
      num_outputs_(num_actions),
      nodes_(std::move(nodes)),
      criterion_(std::move(criterion)) {}

template <rl::ActionSpace Space>
Tree<Space>::Tree(std::string env_id, int obs_dim, std::vector<float> low, std::vector<float> high,
                  std::vector<TreeNode> nodes) requires(Space::kContinuous)
    : env_id_(std::move(env_id)),
      obs_dim_(obs_dim),
      num_outputs_(static_cast<int>(low.size())),
      low_(std::move(low)),
      high_(std::move(high)),
      nodes_(std::move(nodes)),
      criterion_("squared_error") {}

template <rl::ActionSpace Space>
int Tree<Space>::Leaf(std::span<const float> obs) const {
  return LeafOf(nodes_, obs);
}

template <rl::ActionSpace Space>
std::vector<int> Tree<Space>::Path(std::span<const float> obs) const {
  return PathOf(nodes_, obs);
}

template <rl::ActionSpace Space>
int Tree<Space>::depth() const {
  std::vector<int> d(nodes_.size(), 0);
  int best = 0;
  for (size_t i = 0; i < nodes_.size(); ++i) {
    if (nodes_[i].is_leaf()) continue;
    d[nodes_[i].left] = d[nodes_[i].right] = d[i] + 1;
    best = std::max(best, d[i] + 1);
  }
  return best;
}

template <rl::ActionSpace Space>
int Tree<Space>::num_leaves() const {
  return static_cast<int>(
      std::count_if(nodes_.begin(), nodes_.end(), [](const TreeNode& n) { return n.is_leaf(); }));
}

template <rl::ActionSpace Space>
std::vector<double> Tree<Space>::FeatureImportances() const {
  std::vector<double> importance(obs_dim_, 0.0);
  for (const TreeNode& n : nodes_) {
    if (n.is_leaf()) continue;
    const TreeNode& l = nodes_[n.left];
    const TreeNode& r = nodes_[n.right];
    const double decrease = n.weighted_samples * n.impurity - l.weighted_samples * l.impurity -
                            r.weighted_samples * r.impurity;
    if (!n.is_oblique()) {
      importance[n.feature] += decrease;
      continue;
    }
    // An oblique split's decrease is shared equally by the features it reads (their weights are
    // in different units, so no share by weight would mean anything).
    for (int f : n.split_features) importance[f] += decrease / n.split_features.size();
  }
  double total = 0.0;
  for (double v : importance) total += v;
  if (total > 0.0) {
    for (double& v : importance) v /= total;
  }
  return importance;
}

template <rl::ActionSpace Space>
Tree<Space> Tree<Space>::MergeSameActionLeaves() const requires(!Space::kContinuous) {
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
      leaf.split_features.clear();
      leaf.split_weights.clear();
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
  return Tree(env_id_, obs_dim_, num_outputs_, std::move(out), criterion_);
}

template <rl::ActionSpace Space>
bool Tree<Space>::has_oblique_splits() const {
  return std::any_of(nodes_.begin(), nodes_.end(),
                     [](const TreeNode& n) { return n.is_oblique(); });
}

template <rl::ActionSpace Space>
bool Tree<Space>::Equal(const Tree& other) const {
  return env_id_ == other.env_id_ && obs_dim_ == other.obs_dim_ &&
         num_outputs_ == other.num_outputs_ && low_ == other.low_ && high_ == other.high_ &&
         criterion_ == other.criterion_ && nodes_ == other.nodes_;
}

template <rl::ActionSpace Space>
nlohmann::json Tree<Space>::ToJson() const {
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
  // Oblique splits add two arrays and version 2, so that an axis-aligned tree's file is what it
  // was and a reader of version 1 refuses a tree it would misread.
  if (has_oblique_splits()) {
    nodes["split_features"] = nlohmann::json::array();
    nodes["split_weights"] = nlohmann::json::array();
    for (const TreeNode& n : nodes_) {
      nodes["split_features"].push_back(n.split_features);
      nodes["split_weights"].push_back(n.split_weights);
    }
  }
  nlohmann::json j = {{"format", kFormat<Space>},
                      {"version", has_oblique_splits() ? kObliqueFormatVersion : kFormatVersion},
                      {"env_id", env_id_},
                      {"obs_dim", obs_dim_},
                      {"nodes", nodes}};
  if constexpr (kRegression) {
    j["action_low"] = low_;
    j["action_high"] = high_;
  } else {
    j["num_actions"] = num_outputs_;
    j["criterion"] = criterion_;
  }
  return j;
}

template <rl::ActionSpace Space>
absl::StatusOr<Tree<Space>> Tree<Space>::FromJson(const nlohmann::json& j) {
  util::JsonReader r(j);
  const bool oblique = j.is_object() && j.contains("version") && j["version"].is_number_integer() &&
                       j["version"].get<int64_t>() == kObliqueFormatVersion;
  r.ReadHeader(kFormat<Space>, oblique ? kObliqueFormatVersion : kFormatVersion, kWhat<Space>);
  std::string env_id, criterion;
  int obs_dim = 0, num_actions = 0;
  std::vector<float> low, high;
  r.Read("env_id", &env_id);
  r.Read("obs_dim", &obs_dim);
  if constexpr (kRegression) {
    r.Read("action_low", &low);
    r.Read("action_high", &high);
  } else {
    r.Read("num_actions", &num_actions);
    r.Read("criterion", &criterion);
    // A classification criterion; its message names the key.
    absl::StatusOr<Criterion> c = ParseCriterion(criterion);
    if (c.ok() && *c == Criterion::kSquaredError) {
      c = absl::InvalidArgumentError(
          "criterion = 'squared_error' is for regression trees; a decision tree takes gini or "
          "entropy");
    }
    r.Merge("", c.status());
  }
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
  // Feature indices are read as numbers and checked to be integers below.
  std::vector<std::vector<double>> split_features;
  std::vector<std::vector<double>> split_weights;
  if (oblique) {
    n.Read("split_features", &split_features);
    n.Read("split_weights", &split_weights);
  } else if (n.Find("split_features") != nullptr || n.Find("split_weights") != nullptr) {
    n.Fail("split_weights", "oblique splits need format version 2");
  }
  if (!r.ok()) return r.status();

  absl::StatusOr<const envs::EnvSpec*> spec = envs::FindEnv(env_id);
  if (!spec.ok()) return spec.status();
  int outputs = 0;
  if constexpr (kRegression) {
    outputs = (*spec)->action_dim();
    if (!(*spec)->continuous_actions() || obs_dim != (*spec)->obs_dim() ||
        static_cast<int>(low.size()) != outputs || static_cast<int>(high.size()) != outputs) {
      return absl::InvalidArgumentError("regression tree dimensions do not match its environment");
    }
    for (int k = 0; k < outputs; ++k) {
      if (!(low[k] <= high[k])) {
        return absl::InvalidArgumentError("regression tree action bounds are not an interval");
      }
    }
  } else {
    outputs = num_actions;
    if (obs_dim != (*spec)->obs_dim() || num_actions != (*spec)->num_actions()) {
      return absl::InvalidArgumentError("decision tree dimensions do not match its environment");
    }
  }
  const size_t count = feature.size();
  if (count == 0 || threshold.size() != count || left.size() != count || right.size() != count ||
      samples.size() != count || weighted.size() != count || impurity.size() != count ||
      value.size() != count ||
      (oblique && (split_features.size() != count || split_weights.size() != count))) {
    return absl::InvalidArgumentError(
        absl::StrCat(kWhat<Space>, " node arrays differ in length or are empty"));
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
    if (oblique) {
      for (double f : split_features[i]) {
        if (!(f >= 0.0 && f < obs_dim && f == std::floor(f))) {
          return absl::InvalidArgumentError(
              absl::StrCat("nodes.split_features[", i, "]: feature indices must be integers in 0..",
                           obs_dim - 1));
        }
        t.split_features.push_back(static_cast<int>(f));
      }
      t.split_weights = std::move(split_weights[i]);
    }
    // Children after their parent: the class invariant, and it rules out cycles.
    const int self = static_cast<int>(i);
    const bool leaf_ok = t.feature == -1 && t.left == -1 && t.right == -1;
    const bool split_ok = t.feature >= 0 && t.feature < obs_dim && t.left > self &&
                          t.right > self && t.left < static_cast<int>(count) &&
                          t.right < static_cast<int>(count) && !std::isnan(t.threshold);
    const bool value_ok =
        static_cast<int>(t.value.size()) == outputs &&
        std::all_of(t.value.begin(), t.value.end(), [](double v) { return std::isfinite(v); });
    if ((!leaf_ok && !split_ok) || !value_ok || !ObliqueSplitOk(t, obs_dim)) {
      return absl::InvalidArgumentError(absl::StrCat(kWhat<Space>, " node ", i, " is malformed"));
    }
    if constexpr (!kRegression) {
      t.action =
          static_cast<int>(std::max_element(t.value.begin(), t.value.end()) - t.value.begin());
    }
  }
  if constexpr (kRegression) {
    return Tree(env_id, obs_dim, std::move(low), std::move(high), std::move(nodes));
  } else {
    return Tree(env_id, obs_dim, num_actions, std::move(nodes), std::move(criterion));
  }
}

template class Tree<rl::Discrete>;
template class Tree<rl::Box>;

}  // namespace xrl::students
