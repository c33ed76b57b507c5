#include "core/explain/decision_explanation.h"

#include <cmath>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/envs/registry.h"
#include "core/rl/ppo_teacher.h"
#include "core/students/decision_tree.h"
#include "core/students/logistic_regression.h"

namespace xrl::explain {
namespace {

nlohmann::json TreePart(const students::DecisionTree& tree, const envs::EnvSpec& spec,
                        std::span<const float> obs) {
  nlohmann::json path = nlohmann::json::array();
  const std::vector<int> nodes = tree.Path(obs);
  for (size_t k = 0; k + 1 < nodes.size(); ++k) {
    const students::TreeNode& n = tree.nodes()[nodes[k]];
    const double x = obs[n.feature];
    const bool left = x <= n.threshold;
    const std::string& name = spec.observation_names[n.feature];
    path.push_back(
        {{"node", nodes[k]},
         {"feature", n.feature},
         {"name", name},
         {"value", x},
         {"threshold", n.threshold},
         {"op", left ? "<=" : ">"},
         {"text", absl::StrFormat("%s = %.6g %s %.6g", name, x, left ? "<=" : ">", n.threshold)}});
  }
  const students::TreeNode& leaf = tree.nodes()[nodes.back()];
  return {{"path", path},
          {"leaf", {{"node", nodes.back()}, {"samples", leaf.samples}, {"value", leaf.value}}}};
}

nlohmann::json LogRegPart(const students::LogisticRegression& model, const envs::EnvSpec& spec,
                          std::span<const float> obs) {
  const students::LogisticRegression::Contributions c = model.Explain(obs);
  nlohmann::json out = nlohmann::json::array();
  for (size_t k = 0; k < c.classes.size(); ++k) {
    nlohmann::json features = nlohmann::json::array();
    for (int j = 0; j < model.obs_dim(); ++j) {
      features.push_back({{"feature", j},
                          {"name", spec.observation_names[j]},
                          {"contribution", c.per_feature[k][j]}});
    }
    out.push_back({{"action", c.classes[k]},
                   {"action_name", spec.action_names[c.classes[k]]},
                   {"logit", c.logits[k]},
                   {"intercept", c.intercepts[k]},
                   {"features", features}});
  }
  return {{"contributions", out}, {"standardized", model.standardized()}};
}

nlohmann::json TeacherPart(const rl::PpoTeacher& teacher, const envs::EnvSpec& spec,
                           std::span<const float> obs, int action) {
  nlohmann::json sensitivity = nlohmann::json::array();
  std::vector<float> probe(obs.begin(), obs.end());
  std::vector<double> probs(teacher.num_actions());
  for (int j = 0; j < teacher.obs_dim(); ++j) {
    const float h = 1e-3f * std::max(1.0f, std::abs(obs[j]));
    probe[j] = obs[j] + h;
    teacher.ActionProbabilities(probe, probs);
    const double up = std::log(std::max(probs[action], 1e-300));
    probe[j] = obs[j] - h;
    teacher.ActionProbabilities(probe, probs);
    const double down = std::log(std::max(probs[action], 1e-300));
    probe[j] = obs[j];
    sensitivity.push_back({{"feature", j},
                           {"name", spec.observation_names[j]},
                           {"d_log_prob", (up - down) / (2.0 * h)}});
  }
  return {{"value", teacher.Value(obs)}, {"sensitivity", sensitivity}};
}

}  // namespace

absl::StatusOr<nlohmann::json> ExplainDecision(const rl::Policy& policy,
                                               std::span<const float> obs) {
  absl::StatusOr<const envs::EnvSpec*> found = envs::FindEnv(policy.env_id());
  if (!found.ok()) return found.status();
  const envs::EnvSpec& spec = **found;
  if (static_cast<int>(obs.size()) != policy.obs_dim()) {
    return absl::InvalidArgumentError(absl::StrCat("observation has ", obs.size(), " values; ",
                                                   spec.id, " needs ", policy.obs_dim()));
  }
  nlohmann::json observation = nlohmann::json::array();
  for (size_t j = 0; j < obs.size(); ++j) {
    if (!std::isfinite(obs[j])) {
      return absl::InvalidArgumentError(
          absl::StrCat("observation[", j, "] (", spec.observation_names[j], ") is not finite"));
    }
    observation.push_back({{"feature", j},
                           {"name", spec.observation_names[j]},
                           {"value", static_cast<double>(obs[j])}});
  }
  const int action = policy.Act(obs);
  std::vector<double> probs(policy.num_actions());
  policy.ActionProbabilities(obs, probs);
  nlohmann::json out = {{"env_id", spec.id},
                        {"observation", observation},
                        {"action", action},
                        {"action_name", spec.action_names[action]},
                        {"probabilities", probs}};
  if (const auto* tree = dynamic_cast<const students::DecisionTree*>(&policy)) {
    out["model"] = "decision_tree";
    out.update(TreePart(*tree, spec, obs));
  } else if (const auto* logreg = dynamic_cast<const students::LogisticRegression*>(&policy)) {
    out["model"] = "logistic_regression";
    out.update(LogRegPart(*logreg, spec, obs));
  } else if (const auto* teacher = dynamic_cast<const rl::PpoTeacher*>(&policy)) {
    out["model"] = "ppo_teacher";
    out.update(TeacherPart(*teacher, spec, obs, action));
  } else {
    out["model"] = "policy";
  }
  return out;
}

}  // namespace xrl::explain
