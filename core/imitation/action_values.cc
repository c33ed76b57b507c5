#include "core/imitation/action_values.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <span>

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

namespace {

// Q(s, a) for each first step `step(k, copy, obs)` (k < count) from `env`'s state, the teacher
// stepping its own action with `follow(copy, obs)` afterwards; `value(obs)` is its critic.
template <typename Teacher, typename FirstStep, typename Follow>
absl::StatusOr<std::vector<double>> LookAhead(const envs::Env& env, const Teacher& teacher,
                                              int count, const FirstStep& step,
                                              const Follow& follow,
                                              const ActionValueOptions& options) {
  if (absl::Status s = options.Validate(); !s.ok()) return s;
  std::vector<float> obs(env.obs_dim());
  const bool has_critic = teacher.StateValue(obs).has_value();
  if (options.estimator == QEstimator::kCritic && !has_critic) {
    return absl::FailedPreconditionError(
        "q_estimator 'critic' needs a teacher with a value function (a PPO teacher)");
  }
  std::vector<double> q(count);
  for (int a = 0; a < count; ++a) {
    std::unique_ptr<envs::Env> copy = env.Clone();
    // An environment served by another process may not be copyable: its error says why.
    if (absl::Status s = copy->status(); !s.ok()) return s;
    envs::StepResult r = step(a, *copy, obs);
    double value = r.reward;
    if (options.estimator == QEstimator::kCritic) {
      if (!r.terminated) value += options.gamma * *teacher.StateValue(obs);
    } else {
      double discount = options.gamma;
      int k = 0;
      for (; k < options.horizon && !r.terminated && !r.truncated; ++k) {
        r = follow(*copy, obs);
        value += discount * r.reward;
        discount *= options.gamma;
      }
      if (has_critic && !r.terminated && !r.truncated) value += discount * *teacher.StateValue(obs);
    }
    q[a] = value;
  }
  return q;
}

}  // namespace

absl::StatusOr<std::vector<double>> ActionValues(const envs::Env& env, const rl::Policy& teacher,
                                                 const ActionValueOptions& options) {
  return LookAhead(
      env, teacher, env.num_actions(),
      [](int a, envs::Env& copy, std::span<float> obs) { return copy.Step(a, obs); },
      [&](envs::Env& copy, std::span<float> obs) { return copy.Step(teacher.Act(obs), obs); },
      options);
}

absl::StatusOr<std::vector<double>> ContinuousActionValues(
    const envs::Env& env, const rl::ContinuousPolicy& teacher,
    const std::vector<std::vector<float>>& actions, const ActionValueOptions& options) {
  for (const std::vector<float>& a : actions) {
    if (absl::Status s = env.ValidateAction(a); !s.ok()) return s;
  }
  std::vector<float> own(env.action_dim());
  return LookAhead(
      env, teacher, static_cast<int>(actions.size()),
      [&](int k, envs::Env& copy, std::span<float> obs) {
        return copy.Step(std::span<const float>(actions[k]), obs);
      },
      [&](envs::Env& copy, std::span<float> obs) {
        teacher.Act(obs, own);
        return copy.Step(std::span<const float>(own), obs);
      },
      options);
}

std::vector<std::vector<float>> CandidateActions(const envs::BoxSpace& box,
                                                 std::span<const float> teacher_action, int grid) {
  grid = std::max(grid, 2);
  std::vector<std::vector<float>> out;
  out.emplace_back(teacher_action.begin(), teacher_action.end());
  for (int k = 0; k < box.dim(); ++k) {
    const double own = teacher_action[k];
    const double lo = std::isfinite(box.low[k]) ? box.low[k] : own - 1.0;
    const double hi = std::isfinite(box.high[k]) ? box.high[k] : own + 1.0;
    for (int g = 0; g < grid; ++g) {
      std::vector<float> a(teacher_action.begin(), teacher_action.end());
      a[k] = static_cast<float>(lo + (hi - lo) * g / (grid - 1));
      out.push_back(std::move(a));
    }
  }
  return out;
}

double ActionGap(const std::vector<double>& q) {
  if (q.empty()) return 0.0;
  const auto [lo, hi] = std::minmax_element(q.begin(), q.end());
  return *hi - *lo;
}

template <rl::ActionSpace Space>
absl::StatusOr<double> StateWeight(const envs::Env& env, const typename Space::Policy& teacher,
                                   eval::ActionOf<Space> teacher_action,
                                   const ActionValueOptions& options) {
  absl::StatusOr<std::vector<double>> q;
  if constexpr (Space::kContinuous) {
    q = ContinuousActionValues(env, teacher,
                               CandidateActions(env.spec().action_box, teacher_action), options);
  } else {
    q = ActionValues(env, teacher, options);
  }
  if (!q.ok()) return q.status();
  return ActionGap(*q);
}

template absl::StatusOr<double> StateWeight<rl::Discrete>(const envs::Env&, const rl::Policy&, int,
                                                          const ActionValueOptions&);
template absl::StatusOr<double> StateWeight<rl::Box>(const envs::Env&, const rl::ContinuousPolicy&,
                                                     std::span<const float>,
                                                     const ActionValueOptions&);

}  // namespace xrl::imitation
