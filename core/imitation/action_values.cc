#include "core/imitation/action_values.h"

#include <algorithm>

#include "absl/strings/str_cat.h"

namespace xrl::imitation {

absl::Status ActionValueOptions::Validate() const {
  if (!(gamma > 0.0 && gamma <= 1.0)) {
    return absl::InvalidArgumentError(
        absl::StrCat("gamma = ", gamma, " is out of range: allowed (0, 1]"));
  }
  if (estimator == QEstimator::kRollout && (horizon < 1 || horizon > 10000)) {
    return absl::InvalidArgumentError(
        absl::StrCat("horizon = ", horizon, " is out of range: allowed 1..10000"));
  }
  return absl::OkStatus();
}

absl::StatusOr<QEstimator> ParseQEstimator(const std::string& name) {
  if (name == "critic") return QEstimator::kCritic;
  if (name == "rollout") return QEstimator::kRollout;
  return absl::InvalidArgumentError(
      absl::StrCat("q_estimator = '", name, "' is not one of: critic, rollout"));
}

const char* QEstimatorName(QEstimator estimator) {
  return estimator == QEstimator::kCritic ? "critic" : "rollout";
}

absl::StatusOr<std::vector<double>> ActionValues(const envs::Env& env, const rl::Policy& teacher,
                                                 const ActionValueOptions& options) {
  if (absl::Status s = options.Validate(); !s.ok()) return s;
  std::vector<float> obs(env.obs_dim());
  const bool has_critic = teacher.StateValue(obs).has_value();
  if (options.estimator == QEstimator::kCritic && !has_critic) {
    return absl::FailedPreconditionError(
        "q_estimator 'critic' needs a teacher with a value function (a PPO teacher)");
  }
  std::vector<double> q(env.num_actions());
  for (int a = 0; a < env.num_actions(); ++a) {
    std::unique_ptr<envs::Env> copy = env.Clone();
    envs::StepResult r = copy->Step(a, obs);
    double value = r.reward;
    if (options.estimator == QEstimator::kCritic) {
      if (!r.terminated) value += options.gamma * *teacher.StateValue(obs);
    } else {
      double discount = options.gamma;
      int k = 0;
      for (; k < options.horizon && !r.terminated && !r.truncated; ++k) {
        r = copy->Step(teacher.Act(obs), obs);
        value += discount * r.reward;
        discount *= options.gamma;
      }
      if (has_critic && !r.terminated && !r.truncated) value += discount * *teacher.StateValue(obs);
    }
    q[a] = value;
  }
  return q;
}

double ActionGap(const std::vector<double>& q) {
  if (q.empty()) return 0.0;
  const auto [lo, hi] = std::minmax_element(q.begin(), q.end());
  return *hi - *lo;
}

}  // namespace xrl::imitation
