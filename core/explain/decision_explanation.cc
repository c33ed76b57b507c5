#include "core/explain/decision_explanation.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/envs/registry.h"
#include "core/explain/tree_export.h"
#include "core/rl/gaussian_ppo_teacher.h"
#include "core/rl/ppo_teacher.h"
#include "core/students/linear_regression.h"
#include "core/students/logistic_regression.h"
#include "core/students/tree.h"

namespace xrl::explain {

TreeDecision TreePathDecision(std::span<const students::TreeNode> tree, std::span<const int> nodes,
                              const envs::EnvSpec& spec, std::span<const float> obs) {
  TreeDecision out;
  // Invariant: nodes.back() is the leaf; every earlier entry is a split.
  for (size_t k = 0; k + 1 < nodes.size(); ++k) {
    const students::TreeNode& n = tree[nodes[k]];
    PathStep step;
    step.node = nodes[k];
    step.feature = n.feature;
    step.name = SplitExpression(spec, n);
    step.value = students::SplitValue(n, obs);
    step.threshold = n.threshold;
    step.went_left = step.value <= step.threshold;  // the comparison DecisionTree::Path makes
    for (size_t i = 0; i < n.split_weights.size(); ++i) {
      const int f = n.split_features[i];
      step.terms.push_back({.feature = f,
                            .name = spec.observation_names[f],
                            .weight = n.split_weights[i],
                            .value = obs[f],
                            .contribution = n.split_weights[i] * static_cast<double>(obs[f])});
    }
    step.text = absl::StrFormat("%s = %.6g %s %.6g", step.name, step.value,
                                step.went_left ? "<=" : ">", step.threshold);
    out.path.push_back(std::move(step));
  }
  const students::TreeNode& leaf = tree[nodes.back()];
  out.leaf_node = nodes.back();
  out.leaf_samples = leaf.samples;
  out.leaf_value = leaf.value;
  return out;
}

namespace {

TreeDecision TreePart(const students::DecisionTree& tree, const envs::EnvSpec& spec,
                      std::span<const float> obs) {
  return TreePathDecision(tree.nodes(), tree.Path(obs), spec, obs);
}

LinearDecision LogRegPart(const students::LogisticRegression& model, const envs::EnvSpec& spec,
                          std::span<const float> obs) {
  const students::LogisticRegression::Contributions c = model.Explain(obs);
  LinearDecision out;
  out.standardized = model.standardized();
  for (size_t k = 0; k < c.classes.size(); ++k) {
    ClassContribution cls;
    cls.action = c.classes[k];
    cls.action_name = spec.action_names[c.classes[k]];
    cls.logit = c.logits[k];
    cls.intercept = c.intercepts[k];
    for (int j = 0; j < model.obs_dim(); ++j) {
      cls.features.push_back({j, spec.observation_names[j], c.per_feature[k][j]});
    }
    out.contributions.push_back(std::move(cls));
  }
  return out;
}

// log softmax(z)[a] in double, and 1 - softmax(z)[a] without cancellation.
double LogProb(std::span<const double> z, int a, double* one_minus_p) {
  const double mx = *std::max_element(z.begin(), z.end());
  double sum = 0.0, others = 0.0;
  for (size_t k = 0; k < z.size(); ++k) {
    const double e = std::exp(z[k] - mx);
    sum += e;
    if (static_cast<int>(k) != a) others += e;
  }
  if (one_minus_p != nullptr) *one_minus_p = others / sum;
  return z[a] - mx - std::log(sum);
}

// Central differences over the features: for each j, `eval(probe, up)` and `eval(probe, down)` with
// probe = obs but feature j moved by +h and -h, h = 1e-3 max(1, |obs_j|) (a float32, so obs_j +/- h
// is exactly what the policy sees); then `use(j, h)`.
template <typename Out, typename Eval, typename Use>
void CentralDifferences(std::span<const float> obs, Out& up, Out& down, Eval&& eval, Use&& use) {
  std::vector<float> probe(obs.begin(), obs.end());
  for (size_t j = 0; j < obs.size(); ++j) {
    const float h = 1e-3f * std::max(1.0f, std::abs(obs[j]));
    probe[j] = obs[j] + h;
    eval(probe, up);
    probe[j] = obs[j] - h;
    eval(probe, down);
    probe[j] = obs[j];
    use(static_cast<int>(j), h);
  }
}

// The sensitivities of a policy with logits (rl::Policy::ActionLogits), and its margin.
TeacherDecision ScoresPart(const rl::Policy& policy, const envs::EnvSpec& spec,
                           std::span<const float> obs, int action) {
  TeacherDecision out;
  const size_t n = static_cast<size_t>(policy.num_actions());
  std::vector<double> z(n), up_z(n), down_z(n);
  policy.ActionLogits(obs, z);
  if (n > 1) {
    double best_other = -std::numeric_limits<double>::infinity();
    for (size_t k = 0; k < n; ++k) {
      if (static_cast<int>(k) != action) best_other = std::max(best_other, z[k]);
    }
    out.margin = z[static_cast<size_t>(action)] - best_other;
  }
  double one_minus_p = 0.0;
  LogProb(z, action, &one_minus_p);
  auto logits = [&policy](std::span<const float> x, std::vector<double>& logits_out) {
    policy.ActionLogits(x, logits_out);
  };
  CentralDifferences(obs, up_z, down_z, logits, [&](int j, float h) {
    FeatureSensitivity s{j, spec.observation_names[j], 0.0};
    s.d_log_prob = (LogProb(up_z, action, nullptr) - LogProb(down_z, action, nullptr)) / (2.0 * h);
    double largest = 0.0;
    for (size_t k = 0; k < n; ++k)
      largest = std::max({largest, std::abs(up_z[k]), std::abs(down_z[k])});
    const double eps = 4.0 * largest * std::numeric_limits<float>::epsilon() / 2.0;
    s.resolution = 2.0 * one_minus_p * eps / h;
    s.below_resolution = std::abs(s.d_log_prob) <= s.resolution;
    out.sensitivity.push_back(std::move(s));
  });
  return out;
}

// The sensitivities of a continuous-action policy's (clipped) action, by central differences.
std::vector<ActionSensitivity> ActionSensitivities(const rl::ContinuousPolicy& policy,
                                                   const envs::EnvSpec& spec,
                                                   std::span<const float> obs) {
  std::vector<ActionSensitivity> out;
  const size_t m = static_cast<size_t>(policy.action_dim());
  std::vector<float> up(m), down(m);
  auto act = [&policy](std::span<const float> x, std::vector<float>& a) { policy.Act(x, a); };
  CentralDifferences(obs, up, down, act, [&](int j, float h) {
    ActionSensitivity s;
    s.feature = j;
    s.name = spec.observation_names[j];
    double largest = 0.0;
    for (size_t k = 0; k < m; ++k) {
      s.d_action.push_back((static_cast<double>(up[k]) - down[k]) / (2.0 * h));
      largest = std::max(
          {largest, std::abs(static_cast<double>(up[k])), std::abs(static_cast<double>(down[k]))});
    }
    s.resolution = 4.0 * largest * std::numeric_limits<float>::epsilon() / h;
    s.below_resolution = std::all_of(s.d_action.begin(), s.d_action.end(),
                                     [&](double d) { return std::abs(d) <= s.resolution; });
    out.push_back(std::move(s));
  });
  return out;
}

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

// The policy's environment, after checking `obs` against it; sets out->env_id and the
// observation's named values (both explanation kinds have those fields).
template <typename Policy, typename Explanation>
absl::StatusOr<const envs::EnvSpec*> CheckObservation(const Policy& policy,
                                                      std::span<const float> obs,
                                                      Explanation* out) {
  const int obs_dim = policy.obs_dim();
  std::vector<FeatureValue>* named = &out->observation;
  absl::StatusOr<const envs::EnvSpec*> found = envs::FindEnv(policy.env_id());
  if (!found.ok()) return found.status();
  const envs::EnvSpec& spec = **found;
  if (static_cast<int>(obs.size()) != obs_dim) {
    return absl::InvalidArgumentError(
        absl::StrCat("observation has ", obs.size(), " values; ", spec.id, " needs ", obs_dim));
  }
  for (size_t j = 0; j < obs.size(); ++j) {
    if (!std::isfinite(obs[j])) {
      return absl::InvalidArgumentError(
          absl::StrCat("observation[", j, "] (", spec.observation_names[j], ") is not finite"));
    }
    named->push_back({static_cast<int>(j), spec.observation_names[j], static_cast<double>(obs[j])});
  }
  out->env_id = spec.id;
  return &spec;
}

nlohmann::json ToJson(const TreeDecision& t) {
  nlohmann::json path = nlohmann::json::array();
  for (const PathStep& s : t.path) {
    path.push_back({{"node", s.node},
                    {"feature", s.feature},
                    {"name", s.name},
                    {"value", s.value},
                    {"threshold", s.threshold},
                    {"op", s.went_left ? "<=" : ">"},
                    {"text", s.text}});
    if (s.terms.empty()) continue;  // axis-aligned: the form it always had
    nlohmann::json terms = nlohmann::json::array();
    for (const SplitTerm& term : s.terms) {
      terms.push_back({{"feature", term.feature},
                       {"name", term.name},
                       {"weight", term.weight},
                       {"value", term.value},
                       {"contribution", term.contribution}});
    }
    path.back()["terms"] = terms;
  }
  return {{"path", path},
          {"leaf", {{"node", t.leaf_node}, {"samples", t.leaf_samples}, {"value", t.leaf_value}}}};
}

nlohmann::json ToJson(const LinearDecision& l) {
  nlohmann::json contributions = nlohmann::json::array();
  for (const ClassContribution& c : l.contributions) {
    nlohmann::json features = nlohmann::json::array();
    for (const FeatureContribution& f : c.features) {
      features.push_back(
          {{"feature", f.feature}, {"name", f.name}, {"contribution", f.contribution}});
    }
    contributions.push_back({{"action", c.action},
                             {"action_name", c.action_name},
                             {"logit", c.logit},
                             {"intercept", c.intercept},
                             {"features", features}});
  }
  return {{"contributions", contributions}, {"standardized", l.standardized}};
}

nlohmann::json ToJson(const TeacherDecision& t) {
  nlohmann::json sensitivity = nlohmann::json::array();
  for (const FeatureSensitivity& s : t.sensitivity) {
    sensitivity.push_back({{"feature", s.feature},
                           {"name", s.name},
                           {"d_log_prob", s.d_log_prob},
                           {"resolution", s.resolution},
                           {"below_resolution", s.below_resolution}});
  }
  return {{"value", t.value ? nlohmann::json(*t.value) : nlohmann::json(nullptr)},
          {"margin", t.margin ? nlohmann::json(*t.margin) : nlohmann::json(nullptr)},
          {"sensitivity", sensitivity}};
}

}  // namespace

absl::StatusOr<DecisionExplanation> ExplainDecision(const rl::Policy& policy,
                                                    std::span<const float> obs) {
  DecisionExplanation out;
  absl::StatusOr<const envs::EnvSpec*> found = CheckObservation(policy, obs, &out);
  if (!found.ok()) return found.status();
  const envs::EnvSpec& spec = **found;
  out.action = policy.Act(obs);
  out.action_name = spec.action_names[out.action];
  out.probabilities.resize(policy.num_actions());
  policy.ActionProbabilities(obs, out.probabilities);
  if (const auto* tree = dynamic_cast<const students::DecisionTree*>(&policy)) {
    out.model = "decision_tree";
    out.tree = TreePart(*tree, spec, obs);
  } else if (const auto* logreg = dynamic_cast<const students::LogisticRegression*>(&policy)) {
    out.model = "logistic_regression";
    out.logreg = LogRegPart(*logreg, spec, obs);
  } else if (const auto* teacher = dynamic_cast<const rl::PpoTeacher*>(&policy)) {
    out.model = "ppo_teacher";
    out.teacher = ScoresPart(*teacher, spec, obs, out.action);
    out.teacher->value = teacher->Value(obs);
  } else if (std::vector<double> z(static_cast<size_t>(policy.num_actions()));
             policy.ActionLogits(obs, z)) {
    out.model = "imported_teacher";
    out.teacher = ScoresPart(policy, spec, obs, out.action);
  } else {
    out.model = "policy";
  }
  return out;
}

absl::StatusOr<ContinuousDecisionExplanation> ExplainDecision(const rl::ContinuousPolicy& policy,
                                                              std::span<const float> obs) {
  ContinuousDecisionExplanation out;
  absl::StatusOr<const envs::EnvSpec*> found = CheckObservation(policy, obs, &out);
  if (!found.ok()) return found.status();
  const envs::EnvSpec& spec = **found;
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
  } else {
    out.model = dynamic_cast<const rl::GaussianPpoTeacher*>(&policy) != nullptr
                    ? "gaussian_ppo_teacher"
                    : "policy";
    out.sensitivity = ActionSensitivities(policy, spec, obs);
  }
  out.value = policy.StateValue(obs);
  return out;
}

nlohmann::json ToJson(const DecisionExplanation& e) {
  nlohmann::json observation = nlohmann::json::array();
  for (const FeatureValue& f : e.observation) {
    observation.push_back({{"feature", f.feature}, {"name", f.name}, {"value", f.value}});
  }
  nlohmann::json out = {{"env_id", e.env_id},           {"model", e.model},
                        {"observation", observation},   {"action", e.action},
                        {"action_name", e.action_name}, {"probabilities", e.probabilities}};
  if (e.tree.has_value()) out.update(ToJson(*e.tree));
  if (e.logreg.has_value()) out.update(ToJson(*e.logreg));
  if (e.teacher.has_value()) out.update(ToJson(*e.teacher));
  return out;
}

}  // namespace xrl::explain
