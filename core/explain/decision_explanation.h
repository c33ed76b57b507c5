// Why a policy chose its action for one observation, as JSON with the registry's names.
#ifndef XRL_CORE_EXPLAIN_DECISION_EXPLANATION_H_
#define XRL_CORE_EXPLAIN_DECISION_EXPLANATION_H_

#include <nlohmann/json.hpp>
#include <span>

#include "absl/status/statusor.h"
#include "core/rl/policy.h"

namespace xrl::explain {

// Common keys: "env_id", "model" (decision_tree | logistic_regression | ppo_teacher | policy),
// "observation" [{feature, name, value}], "action", "action_name", "probabilities".
//  * decision tree: "path" [{node, feature, name, value, threshold, op ("<=" or ">"),
//    "text": "Pole Angular Velocity = 0.31 > 0.097"}], "leaf" {node, samples, value}.
//  * logistic regression: "contributions" [{action, action_name, logit, intercept,
//    features: [{feature, name, contribution}]}] (logit = intercept + sum of contributions).
//  * PPO teacher: "value" (critic) and "sensitivity" [{feature, name, d_log_prob}]: the central
//    finite-difference derivative of the chosen action's log-probability with respect to each raw
//    feature (step 1e-3 * max(1, |x|)).
// InvalidArgumentError if `obs` has the wrong length or a non-finite value.
absl::StatusOr<nlohmann::json> ExplainDecision(const rl::Policy& policy,
                                               std::span<const float> obs);

}  // namespace xrl::explain

#endif  // XRL_CORE_EXPLAIN_DECISION_EXPLANATION_H_
