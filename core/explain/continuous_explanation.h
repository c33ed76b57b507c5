// Why a continuous-action policy took its action for one observation, with the registry's
// feature and action names (ExplainDecision's counterpart for rl::ContinuousPolicy).
#ifndef XRL_CORE_EXPLAIN_CONTINUOUS_EXPLANATION_H_
#define XRL_CORE_EXPLAIN_CONTINUOUS_EXPLANATION_H_

#include <optional>
#include <span>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "core/explain/decision_explanation.h"
#include "core/rl/continuous_policy.h"

namespace xrl::explain {

struct ContinuousDecisionExplanation {
  std::string env_id;
  // "regression_tree", "linear_regression", "gaussian_ppo_teacher" or "policy" (another kind).
  std::string model;
  std::vector<FeatureValue> observation;
  // The policy's Act: its deterministic action, clipped to the action box, one value per
  // component, in the action's units.
  std::vector<double> action;
  std::vector<std::string> action_names;  // the components' ("Torque")
  // For people: "Torque = 1.73" (components joined by ", ", %.6g).
  std::string text;
  // Regression trees: the path; leaf_value is the leaf's mean action per component (as fitted,
  // before clipping).
  std::optional<TreeDecision> tree;
  // Linear students: one ClassContribution per action component (`action` its index), whose
  // `logit` is the component's unclipped prediction = intercept + the features' coef * x.
  std::optional<LinearDecision> linear;
  // Policies with a critic (the Gaussian PPO teacher): its state value.
  std::optional<double> value;
};

// InvalidArgumentError if `obs` has the wrong length or a non-finite value (naming the feature).
absl::StatusOr<ContinuousDecisionExplanation> ExplainContinuousDecision(
    const rl::ContinuousPolicy& policy, std::span<const float> obs);

}  // namespace xrl::explain

#endif  // XRL_CORE_EXPLAIN_CONTINUOUS_EXPLANATION_H_
