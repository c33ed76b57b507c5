#include "core/explain/continuous_explanation.h"

#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/envs/registry.h"
#include "core/rl/gaussian_ppo_teacher.h"
#include "core/students/linear_regression.h"
#include "core/students/regression_tree.h"

namespace xrl::explain {
namespace {

LinearDecision LinearPart(const students::LinearStudent& model, const envs::EnvSpec& spec,
                          std::span<const float> obs) {
  LinearDecision out;
  std::vector<double> prediction(model.action_dim());
  model.Predict(obs, prediction);
  for (int k = 0; k < model.action_dim(); ++k) {
    ClassContribution component;
    component.action = k;
    component.action_name = spec.action_names[k];
    component.logit = prediction[k];
    component.intercept = model.intercept()[k];
    const std::vector<double> c = model.Contributions(obs, k);
    for (int j = 0; j < model.obs_dim(); ++j) {
      component.features.push_back({j, spec.observation_names[j], c[j]});
    }
    out.contributions.push_back(std::move(component));
  }
  return out;
}

}  // namespace

absl::StatusOr<ContinuousDecisionExplanation> ExplainContinuousDecision(
    const rl::ContinuousPolicy& policy, std::span<const float> obs) {
  absl::StatusOr<const envs::EnvSpec*> found = envs::FindEnv(policy.env_id());
  if (!found.ok()) return found.status();
  const envs::EnvSpec& spec = **found;
  if (static_cast<int>(obs.size()) != policy.obs_dim()) {
    return absl::InvalidArgumentError(absl::StrCat("observation has ", obs.size(), " values; ",
                                                   spec.id, " needs ", policy.obs_dim()));
  }
  ContinuousDecisionExplanation out;
  out.env_id = spec.id;
  for (size_t j = 0; j < obs.size(); ++j) {
    if (!std::isfinite(obs[j])) {
      return absl::InvalidArgumentError(
          absl::StrCat("observation[", j, "] (", spec.observation_names[j], ") is not finite"));
    }
    out.observation.push_back(
        {static_cast<int>(j), spec.observation_names[j], static_cast<double>(obs[j])});
  }
  std::vector<float> action(policy.action_dim());
  policy.Act(obs, action);
  for (int k = 0; k < policy.action_dim(); ++k) {
    out.action.push_back(action[k]);
    out.action_names.push_back(spec.action_names[k]);
    absl::StrAppend(&out.text, k == 0 ? "" : ", ",
                    absl::StrFormat("%s = %.6g", spec.action_names[k], action[k]));
  }
  if (const auto* tree = dynamic_cast<const students::RegressionTree*>(&policy)) {
    out.model = "regression_tree";
    out.tree = TreePathDecision(tree->nodes(), tree->Path(obs), spec, obs);
  } else if (const auto* linear = dynamic_cast<const students::LinearStudent*>(&policy)) {
    out.model = "linear_regression";
    out.linear = LinearPart(*linear, spec, obs);
  } else if (dynamic_cast<const rl::GaussianPpoTeacher*>(&policy) != nullptr) {
    out.model = "gaussian_ppo_teacher";
  } else {
    out.model = "policy";
  }
  out.value = policy.StateValue(obs);
  return out;
}

}  // namespace xrl::explain
