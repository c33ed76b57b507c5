// Why a policy chose its action for one observation, with the registry's feature and action names:
// for either action kind (rl::Policy, rl::ContinuousPolicy), the observation's named values, the
// action, and the model's own reasons (a tree's path, a linear model's per-feature contributions,
// a teacher's critic).
#ifndef XRL_CORE_EXPLAIN_DECISION_EXPLANATION_H_
#define XRL_CORE_EXPLAIN_DECISION_EXPLANATION_H_

#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "core/envs/env_spec.h"
#include "core/rl/continuous_policy.h"
#include "core/rl/policy.h"
#include "core/students/tree.h"

namespace xrl::explain {

struct FeatureValue {
  int feature = 0;
  std::string name;
  double value = 0.0;
};

// One term weight * x[feature] of an oblique split's weighted sum.
struct SplitTerm {
  int feature = 0;
  std::string name;
  double weight = 0.0;        // in the feature's own units
  double value = 0.0;         // the observation's (float32) value
  double contribution = 0.0;  // weight * value: the term's share of value - threshold + threshold
};

// One test on the path from a tree's root to the observation's leaf.
struct PathStep {
  int node = 0;
  int feature = 0;         // an oblique split's first feature
  std::string name;        // the feature's, or an oblique split's weighted sum (SplitExpression)
  double value = 0.0;      // the observation's (float32) value, or the weighted sum (double)
  double threshold = 0.0;  // the node's
  bool went_left = false;  // value <= threshold
  std::string text;        // "Pole Angular Velocity = 0.31 > 0.097"
  // Oblique splits only: the sum's terms in order (their contributions add up to value, so
  // value - threshold = sum of contributions - threshold).
  std::vector<SplitTerm> terms = {};
};

struct TreeDecision {
  std::vector<PathStep> path;
  int leaf_node = 0;
  int leaf_samples = 0;
  std::vector<double> leaf_value;  // weighted class counts at the leaf
};

struct FeatureContribution {
  int feature = 0;
  std::string name;
  double contribution = 0.0;  // weight * (standardised) value, logit units
};

struct ClassContribution {
  int action = 0;
  std::string action_name;
  double logit = 0.0;  // intercept + sum of the contributions
  double intercept = 0.0;
  std::vector<FeatureContribution> features;
};

struct LinearDecision {
  std::vector<ClassContribution> contributions;
  bool standardized = false;
};

struct FeatureSensitivity {
  int feature = 0;
  std::string name;
  // Central finite-difference derivative of the chosen action's log-probability with respect to
  // the raw feature (step 1e-3 * max(1, |x|), a float32), computed in double from the policy's
  // logits (log p = z_a - logsumexp(z)), so that a near-certain policy's tiny derivatives are not
  // float32 rounding of probabilities near 1.
  double d_log_prob = 0.0;
  // What float32 rounding of the logits alone can produce: 2 (1 - p(action)) * eps / step, eps =
  // 4 float32 ulps of the largest |logit|. |d_log_prob| <= resolution: below_resolution.
  double resolution = 0.0;
  bool below_resolution = false;
};

// How strongly one feature sways a continuous-action teacher's action.
struct ActionSensitivity {
  int feature = 0;
  std::string name;
  // Per action component, the central finite-difference derivative of the action the policy
  // takes (clipped to the action box, so 0 where clipping holds it at a bound) with respect to
  // the raw feature (step 1e-3 * max(1, |x|), a float32), in action units per feature unit.
  std::vector<double> d_action;
  // What float32 rounding of the actions alone can produce: (4 float32 ulps of the largest
  // |action|) / step. below_resolution: every component's |d_action| <= resolution.
  double resolution = 0.0;
  bool below_resolution = false;
};

struct TeacherDecision {
  // The critic's (PpoTeacher::Value); none for a teacher without one (an imported ONNX policy).
  std::optional<double> value;
  std::vector<FeatureSensitivity> sensitivity;
  // Discrete actions: the chosen action's logit minus the best other action's (logit units, >=
  // 0 up to ties); none with one action.
  std::optional<double> margin;
};

struct DecisionExplanation {
  std::string env_id;
  // "decision_tree", "logistic_regression", "ppo_teacher", "imported_teacher" (another policy
  // with logits: an imported ONNX teacher) or "policy" (another kind).
  std::string model;
  std::vector<FeatureValue> observation;
  int action = 0;
  std::string action_name;
  std::vector<double> probabilities;
  // Exactly one is set for the known models (teacher: PPO and imported teachers), none for
  // another policy.
  std::optional<TreeDecision> tree;
  std::optional<LinearDecision> logreg;
  std::optional<TeacherDecision> teacher;
};

struct ContinuousDecisionExplanation {
  std::string env_id;
  // "regression_tree", "linear_regression", "gaussian_ppo_teacher" or "policy" (another kind: an
  // imported ONNX teacher, which xrl_core cannot name).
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
  // Teachers (every policy that is not a regression tree or linear student: Gaussian PPO and
  // imported ONNX teachers): one per feature, indexed like the observation (d_action set).
  std::vector<ActionSensitivity> sensitivity;
};

// The path part of a tree's explanation: `nodes` are the node indices from the root to the leaf
// (Tree::Path of `obs`), `tree` the tree's nodes. The leaf's value
// is copied as stored (class counts, or a regression leaf's mean action).
TreeDecision TreePathDecision(std::span<const students::TreeNode> tree, std::span<const int> nodes,
                              const envs::EnvSpec& spec, std::span<const float> obs);

// InvalidArgumentError if `obs` has the wrong length or a non-finite value (naming the feature).
absl::StatusOr<DecisionExplanation> ExplainDecision(const rl::Policy& policy,
                                                    std::span<const float> obs);
absl::StatusOr<ContinuousDecisionExplanation> ExplainDecision(const rl::ContinuousPolicy& policy,
                                                              std::span<const float> obs);

// The JSON form (for files and the library's users): "env_id", "model", "observation"
// [{feature, name, value}], "action", "action_name", "probabilities"; trees "path" [{node,
// feature, name, value, threshold, op ("<=" or ">"), text}], "leaf" {node, samples, value};
// logistic regression "contributions" [{action, action_name, logit, intercept, features:
// [{feature, name, contribution}]}], "standardized"; teachers "value" (null without a critic),
// "margin" (null with one action), "sensitivity" [{feature, name, d_log_prob, resolution,
// below_resolution}].
nlohmann::json ToJson(const DecisionExplanation& e);

}  // namespace xrl::explain

#endif  // XRL_CORE_EXPLAIN_DECISION_EXPLANATION_H_
