#include "core/students/regression_tree.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "core/envs/registry.h"
#include "core/students/tree_nodes.h"
#include "core/util/json_reader.h"

namespace xrl::students {

RegressionTree::RegressionTree(std::string env_id, int obs_dim, std::vector<float> low,
                               std::vector<float> high, std::vector<TreeNode> nodes)
    : env_id_(std::move(env_id)),
      obs_dim_(obs_dim),
      low_(std::move(low)),
      high_(std::move(high)),
      nodes_(std::move(nodes)) {}

void RegressionTree::Act(std::span<const float> obs, std::span<float> action) const {
  const std::vector<double>& value = nodes_[Leaf(obs)].value;
  for (int k = 0; k < action_dim(); ++k) {
    action[k] = std::clamp(static_cast<float>(value[k]), low_[k], high_[k]);
  }
}

std::span<const double> RegressionTree::Predict(std::span<const float> obs) const {
  return nodes_[Leaf(obs)].value;
}

int RegressionTree::Leaf(std::span<const float> obs) const { return LeafOf(nodes_, obs); }
std::vector<int> RegressionTree::Path(std::span<const float> obs) const {
  return PathOf(nodes_, obs);
}
int RegressionTree::depth() const { return TreeDepth(nodes_); }
int RegressionTree::num_leaves() const { return CountLeaves(nodes_); }
std::vector<double> RegressionTree::FeatureImportances() const {
  return TreeFeatureImportances(nodes_, obs_dim_);
}

bool RegressionTree::Equal(const RegressionTree& other) const {
  return env_id_ == other.env_id_ && obs_dim_ == other.obs_dim_ && low_ == other.low_ &&
         high_ == other.high_ && nodes_ == other.nodes_;
}

nlohmann::json RegressionTree::ToJson() const {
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
  return {{"format", "xrl.regression_tree"},
          {"version", kFormatVersion},
          {"env_id", env_id_},
          {"obs_dim", obs_dim_},
          {"action_low", low_},
          {"action_high", high_},
          {"nodes", nodes}};
}

absl::StatusOr<RegressionTree> RegressionTree::FromJson(const nlohmann::json& j) {
  util::JsonReader r(j);
  r.ReadHeader("xrl.regression_tree", kFormatVersion, "regression tree");
  std::string env_id;
  int obs_dim = 0;
  std::vector<float> low, high;
  r.Read("env_id", &env_id);
  r.Read("obs_dim", &obs_dim);
  r.Read("action_low", &low);
  r.Read("action_high", &high);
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
  const int action_dim = (*spec)->action_dim();
  if (!(*spec)->continuous_actions() || obs_dim != (*spec)->obs_dim() ||
      static_cast<int>(low.size()) != action_dim || static_cast<int>(high.size()) != action_dim) {
    return absl::InvalidArgumentError("regression tree dimensions do not match its environment");
  }
  for (int k = 0; k < action_dim; ++k) {
    if (!(low[k] <= high[k])) {
      return absl::InvalidArgumentError("regression tree action bounds are not an interval");
    }
  }
  const size_t count = feature.size();
  if (count == 0 || threshold.size() != count || left.size() != count || right.size() != count ||
      samples.size() != count || weighted.size() != count || impurity.size() != count ||
      value.size() != count) {
    return absl::InvalidArgumentError("regression tree node arrays differ in length or are empty");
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
                          t.right < static_cast<int>(count) && !std::isnan(t.threshold);
    const bool value_ok =
        static_cast<int>(t.value.size()) == action_dim &&
        std::all_of(t.value.begin(), t.value.end(), [](double v) { return std::isfinite(v); });
    if ((!leaf_ok && !split_ok) || !value_ok) {
      return absl::InvalidArgumentError(absl::StrCat("regression tree node ", i, " is malformed"));
    }
  }
  return RegressionTree(env_id, obs_dim, std::move(low), std::move(high), std::move(nodes));
}

}  // namespace xrl::students
