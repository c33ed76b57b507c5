// A fitted regression tree for a continuous-action environment: the flat TreeNode vector of
// DecisionTree, with each node's `value` holding the mean (weighted) training target per action
// component instead of class counts (`action` is unused and 0).
#ifndef XRL_CORE_STUDENTS_REGRESSION_TREE_H_
#define XRL_CORE_STUDENTS_REGRESSION_TREE_H_

#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "core/data/continuous_dataset.h"
#include "core/rl/continuous_policy.h"
#include "core/students/decision_tree.h"

namespace xrl::students {

// Immutable after construction; thread-safe const methods.
// Invariant: nodes_[0] is the root; children have larger indices than their parent; every node's
// value has action_dim() entries; node impurity is the mean squared error around value.
class RegressionTree final : public rl::ContinuousPolicy {
 public:
  static constexpr int kFormatVersion = 1;

  // `low`/`high`: the action box Act clips to (action_dim entries each).
  RegressionTree(std::string env_id, int obs_dim, std::vector<float> low, std::vector<float> high,
                 std::vector<TreeNode> nodes);

  const std::string& env_id() const override { return env_id_; }
  int obs_dim() const override { return obs_dim_; }
  int action_dim() const override { return static_cast<int>(low_.size()); }
  // The leaf's value, rounded to float32 and clipped to the action box.
  void Act(std::span<const float> obs, std::span<float> action) const override;
  // The leaf's value as fitted (double, unclipped): scikit-learn's predict.
  std::span<const double> Predict(std::span<const float> obs) const;

  int Leaf(std::span<const float> obs) const;
  std::vector<int> Path(std::span<const float> obs) const;
  const std::vector<TreeNode>& nodes() const { return nodes_; }
  int depth() const;
  int num_leaves() const;
  std::vector<double> FeatureImportances() const;

  bool Equal(const RegressionTree& other) const;

  // Versioned flat form: {"format": "xrl.regression_tree", "version", "env_id", "obs_dim",
  // "action_low", "action_high", "nodes": {"feature", "threshold", "left", "right", "samples",
  // "weighted_samples", "impurity", "value": [[..]..]}} (arrays indexed by node).
  nlohmann::json ToJson() const;
  // Checks the structure (child indices after their parent, in range; features in range; value
  // sizes) and that env_id is a continuous-action environment of this size.
  static absl::StatusOr<RegressionTree> FromJson(const nlohmann::json& j);

 private:
  std::string env_id_;
  int obs_dim_;
  std::vector<float> low_;
  std::vector<float> high_;
  std::vector<TreeNode> nodes_;
};

}  // namespace xrl::students

#endif  // XRL_CORE_STUDENTS_REGRESSION_TREE_H_
