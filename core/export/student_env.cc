#include "core/export/student_env.h"

#include <cmath>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "core/envs/registry.h"

namespace xrl::exports {
namespace {

absl::StatusOr<const envs::EnvSpec*> DiscreteEnv(const std::string& env_id, int obs_dim,
                                                 int num_actions) {
  absl::StatusOr<const envs::EnvSpec*> env = envs::FindEnv(env_id);
  if (!env.ok()) return absl::InvalidArgumentError(env.status().message());
  if ((*env)->continuous_actions() || (*env)->num_actions() < 1) {
    return absl::InvalidArgumentError(
        absl::StrCat(env_id, " has continuous actions: only classifiers are exported"));
  }
  if (obs_dim != (*env)->obs_dim() || num_actions != (*env)->num_actions()) {
    return absl::InvalidArgumentError(
        absl::StrCat("the student has ", obs_dim, " features and ", num_actions, " actions; ",
                     env_id, " has ", (*env)->obs_dim(), " and ", (*env)->num_actions()));
  }
  return env;
}

}  // namespace

absl::StatusOr<const envs::EnvSpec*> CheckTreeForExport(const students::DecisionTree& tree) {
  absl::StatusOr<const envs::EnvSpec*> env =
      DiscreteEnv(tree.env_id(), tree.obs_dim(), tree.num_actions());
  if (!env.ok()) return env;
  const std::vector<students::TreeNode>& nodes = tree.nodes();
  const int count = static_cast<int>(nodes.size());
  if (count == 0) return absl::InvalidArgumentError("the tree has no nodes");
  // Depth of each node; children have larger indices than their parent (DecisionTree's
  // invariant, checked here because the exporters rely on it to terminate).
  std::vector<int> depth(count, -1);
  depth[0] = 0;
  for (int i = 0; i < count; ++i) {
    const students::TreeNode& n = nodes[i];
    const std::string where = absl::StrCat("tree node ", i, ": ");
    if (depth[i] < 0) return absl::InvalidArgumentError(absl::StrCat(where, "unreachable"));
    if (depth[i] > kMaxExportDepth) {
      return absl::InvalidArgumentError(
          absl::StrCat(where, "deeper than ", kMaxExportDepth, " levels"));
    }
    if (n.action < 0 || n.action >= tree.num_actions()) {
      return absl::InvalidArgumentError(absl::StrCat(where, "action out of range"));
    }
    if (static_cast<int>(n.value.size()) != tree.num_actions()) {
      return absl::InvalidArgumentError(absl::StrCat(where, "one class count per action needed"));
    }
    for (double v : n.value) {
      if (!std::isfinite(v) || v < 0.0) {
        return absl::InvalidArgumentError(absl::StrCat(where, "a class count is not finite"));
      }
    }
    if (n.is_leaf()) continue;
    if (n.feature >= tree.obs_dim() || std::isnan(n.threshold)) {
      return absl::InvalidArgumentError(absl::StrCat(where, "feature or threshold invalid"));
    }
    for (int child : {n.left, n.right}) {
      if (child <= i || child >= count || depth[child] >= 0) {
        return absl::InvalidArgumentError(absl::StrCat(where, "child index invalid"));
      }
      depth[child] = depth[i] + 1;
    }
  }
  return env;
}

absl::StatusOr<const envs::EnvSpec*> CheckLogRegForExport(
    const students::LogisticRegression& model) {
  absl::StatusOr<const envs::EnvSpec*> env =
      DiscreteEnv(model.env_id(), model.obs_dim(), model.num_actions());
  if (!env.ok()) return env;
  const std::vector<int>& classes = model.classes();
  if (classes.empty()) return absl::InvalidArgumentError("the logistic regression has no classes");
  for (size_t i = 0; i < classes.size(); ++i) {
    if (classes[i] < 0 || classes[i] >= model.num_actions() ||
        (i > 0 && classes[i] <= classes[i - 1])) {
      return absl::InvalidArgumentError("the logistic regression's classes are invalid");
    }
  }
  const int64_t rows = classes.size() == 2 ? 1 : static_cast<int64_t>(classes.size());
  if (classes.size() > 1 &&
      (model.coef().rows() != rows || model.coef().cols() != model.obs_dim() ||
       model.intercept().size() != rows)) {
    return absl::InvalidArgumentError("the logistic regression's weights have the wrong shape");
  }
  if (!model.coef().allFinite() || !model.intercept().allFinite()) {
    return absl::InvalidArgumentError("a logistic-regression weight is not finite");
  }
  if (model.standardized()) {
    if (static_cast<int>(model.feature_mean().size()) != model.obs_dim() ||
        static_cast<int>(model.feature_scale().size()) != model.obs_dim()) {
      return absl::InvalidArgumentError("the standardisation has the wrong size");
    }
    for (int j = 0; j < model.obs_dim(); ++j) {
      if (!std::isfinite(model.feature_mean()[j]) || !(model.feature_scale()[j] > 0.0) ||
          !std::isfinite(model.feature_scale()[j])) {
        return absl::InvalidArgumentError(
            absl::StrCat("the standardisation of feature ", j, " is invalid"));
      }
    }
  }
  return env;
}

}  // namespace xrl::exports
